#include "learners/policy/training_streams.h"

#include "core/util/check.h"

namespace g2p::learners {

void TrainingStreams::Register(ConfigSchema& s) {
  s.Add("rng_streams", &version,
        "how training steps derive their random streams: 2, one per purpose; 1, the overlapping "
        "streams of runs stored before 2026-12-23 (to reproduce them)");
  s.MarkOmittedAt("rng_streams", "1");
}

void TrainingStreams::Validate(const char* learner) const {
  if (version != 1 && version != 2) G2P_FAIL(learner, " key 'rng_streams' must be 1 or 2, got ", version);
}

Rng TrainingStreams::At(uint64_t seed, StepPurpose purpose, int64_t step) const {
  G2P_CHECK(step >= 0 && step < (int64_t{1} << 40), step);
  const auto p = static_cast<uint64_t>(purpose), s = static_cast<uint64_t>(step);
  return Rng(seed, version == 1 ? 1000 * p + s : (p << 40) + s);
}

}  // namespace g2p::learners
