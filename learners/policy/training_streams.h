// The random streams one training step of a policy learner draws from: its minibatch (rows, a
// diffusion timestep or flow time, feature shifts), its dropout masks and its noise. Each
// (purpose, step) is a stream of its own, so no number drawn for one use is drawn again for
// another.
//
// Version 1, which every run stored before 2026-12-23 used, numbered the streams
// 1000·purpose + step: from step 1000 on, a purpose's stream was another's of an earlier step
// (stream 3000 was step 0's noise, step 1000's dropout and step 2000's minibatch draw).
// Version 2 gives each purpose a block of 2⁴⁰
// steps. The learners' `rng_streams` key selects it and is left out of a run's identity at 1,
// so a stored run keeps its hash and resumes, and setting 1 reproduces it.
#pragma once

#include <cstdint>

#include "core/random/rng.h"
#include "core/util/config.h"

namespace g2p::learners {

enum class StepPurpose : uint64_t { kBatch = 1, kDropout = 2, kNoise = 3 };

struct TrainingStreams {
  int64_t version = 2;
  void Register(ConfigSchema& s);
  void Validate(const char* learner) const;  // throws naming the key
  Rng At(uint64_t seed, StepPurpose purpose, int64_t step) const;
};

}  // namespace g2p::learners
