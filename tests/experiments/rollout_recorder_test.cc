// The rollout recorder writes demo_<i> for rollout i whatever order the rollouts finish in, and
// refuses to finish with a rollout missing.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/util/check.h"
#include "experiments/pipeline/rollout_recorder.h"
#include "tests/testing/demos.h"
#include "tests/testing/learners.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

// Small demos whose seeds say which rollout each is.
std::vector<Demo> Rollouts(int n) {
  std::vector<Demo> d = testing::SmallDemos(n).demos;
  for (int i = 0; i < n; ++i) d[i].seed = 100 + i;
  return d;
}

TEST(RolloutRecorder, WritesRolloutsInTheirOrderNotTheOrderTheyFinish) {
  const std::string path = testing::ScratchPath("rollout_recorder", "ordered.h5");
  std::vector<Demo> demos = Rollouts(4);
  pipeline::RolloutRecorder recorder(path, R"({"task": "pour"})");
  for (const int i : {2, 0, 3, 1}) recorder.Add(i, std::move(demos[i]));
  recorder.Finish(4);
  const DemosFile f = ReadDemos(path);
  ASSERT_EQ(f.demos.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.demos[i].seed, 100 + i);
  EXPECT_FALSE(fs::exists(path + ".partial"));
}

TEST(RolloutRecorder, RefusesToFinishWithARolloutMissing) {
  const std::string path = testing::ScratchPath("rollout_recorder", "missing.h5");
  std::vector<Demo> demos = Rollouts(3);
  pipeline::RolloutRecorder recorder(path, R"({"task": "pour"})");
  recorder.Add(0, std::move(demos[0]));
  recorder.Add(2, std::move(demos[2]));
  EXPECT_THROW(recorder.Finish(3), Error);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace g2p
