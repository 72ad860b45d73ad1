// The training steps' random streams: version 1 is the numbering runs stored before the streams
// were separated used (so setting it reproduces them), overlap included; version 2 gives every
// (purpose, step) a stream of its own.
#include "learners/policy/training_streams.h"

#include <gtest/gtest.h>

#include <set>

#include "tests/testing/errors.h"

namespace g2p::learners {
namespace {

uint64_t First(Rng r) {
  return r.NextU64();
}

TEST(TrainingStreams, VersionOneIsTheOldNumberingOverlapIncluded) {
  const TrainingStreams v1{1};
  for (int64_t step : {0, 7, 1999, 2500})
    for (uint64_t p : {1, 2, 3})
      EXPECT_EQ(First(v1.At(5, static_cast<StepPurpose>(p), step)), First(Rng(5, 1000 * p + step))) << p << " " << step;
  EXPECT_EQ(First(v1.At(5, StepPurpose::kBatch, 2000)), First(v1.At(5, StepPurpose::kNoise, 0)))
      << "the overlap version 1 is kept for";
}

TEST(TrainingStreams, VersionTwoGivesEveryPurposeAndStepItsOwnStream) {
  const TrainingStreams v2;
  ASSERT_EQ(v2.version, 2);
  std::set<uint64_t> seen;
  for (int64_t step = 0; step < 4000; ++step)
    for (StepPurpose p : {StepPurpose::kBatch, StepPurpose::kDropout, StepPurpose::kNoise})
      EXPECT_TRUE(seen.insert(First(v2.At(5, p, step))).second) << static_cast<int>(p) << " " << step;
  EXPECT_NE(First(v2.At(5, StepPurpose::kBatch, 0)), First(v2.At(6, StepPurpose::kBatch, 0))) << "seeds differ";
}

TEST(TrainingStreams, TheKeyIsLeftOutOfARunsIdentityAtVersionOneAndChecked) {
  TrainingStreams streams;
  ConfigSchema s("act");
  streams.Register(s);
  EXPECT_EQ(s.Canonical(), "rng_streams=2\n");
  s.Set("rng_streams", "1");
  EXPECT_EQ(s.Canonical(), "") << "a stored run's text, written before the key existed";
  TrainingStreams loaded;
  ConfigSchema back("act");
  loaded.Register(back);
  back.SetCanonical("steps=3\n", "old.safetensors");
  EXPECT_EQ(loaded.version, 1) << "a text without the key means the streams it was trained with";
  back.SetCanonical("rng_streams=2\n", "new.safetensors");
  EXPECT_EQ(loaded.version, 2);
  loaded.version = 3;
  EXPECT_EQ(testing::ErrorOf([&] { loaded.Validate("act"); }), "act key 'rng_streams' must be 1 or 2, got 3");
}

}  // namespace
}  // namespace g2p::learners
