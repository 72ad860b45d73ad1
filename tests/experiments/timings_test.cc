// The registry's time estimates (Timings): a training's or evaluation's rate is kept per learner,
// so a store that has measured ACT does not estimate Diffusion Policy at ACT's speed.
#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/registry/runner.h"

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;

Stage Train(const std::string& learner, double samples) {
  Stage s;
  s.kind = "train";
  s.rate_key = "train/" + learner;
  s.work = samples;
  return s;
}

TEST(Timings, AStageIsEstimatedAtItsLearnersRateThenItsKinds) {
  const fs::path store = fs::path(::testing::TempDir()) / "timings_store";
  fs::remove_all(store);
  fs::create_directories(store);
  Timings t(store.string());
  // Nothing measured: a learner's own default (350 and 1000 samples/s); one without: the kind's (150).
  EXPECT_DOUBLE_EQ(t.Estimate(Train("act", 3500)), 10.0);
  EXPECT_DOUBLE_EQ(t.Estimate(Train("diffusion", 3500)), 3.5);
  EXPECT_DOUBLE_EQ(t.Estimate(Train("a_new_learner", 1500)), 10.0);

  t.Record(Train("act", 1000), 20.0);  // this store's ACT: 50 samples/s
  EXPECT_DOUBLE_EQ(t.Estimate(Train("act", 1000)), 20.0);
  EXPECT_DOUBLE_EQ(t.Estimate(Train("diffusion", 3500)), 3.5) << "not at ACT's measured rate";
  EXPECT_DOUBLE_EQ(t.Estimate(Train("a_new_learner", 1000)), 20.0) << "the kind's measured rate";

  const Timings reloaded(store.string());  // the measurements are the store's, for the next run
  EXPECT_DOUBLE_EQ(reloaded.Estimate(Train("act", 1000)), 20.0);
  Stage play;
  play.kind = "play";
  play.work = 2;
  EXPECT_DOUBLE_EQ(reloaded.Estimate(play), 8.0);  // 4 s a player-minute, by default
}

}  // namespace
}  // namespace g2p::registry
