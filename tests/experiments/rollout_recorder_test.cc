// The rollout recorder writes demo_<i> for rollout i whatever order the rollouts finish in, and
// refuses to finish with a rollout missing.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/util/check.h"
#include "experiments/pipeline/rollout_recorder.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

// A one-step demo whose seed says which rollout it is.
Demo Tiny(int64_t seed) {
  Demo d;
  d.steps = 1;
  d.actions = {0, 0, 0, 0, 0, 0, -1};
  d.rewards = {0};
  d.dones = {0};
  d.states = {0.5};
  d.state_dim = 1;
  d.ee_pos = d.ee_ori = {0, 0, 0};
  d.gripper_states = {0.04, -0.04};
  d.joint_states.assign(7, 0.0);
  d.seed = seed;
  return d;
}

TEST(RolloutRecorder, WritesRolloutsInTheirOrderNotTheOrderTheyFinish) {
  const fs::path dir = fs::temp_directory_path() / "g2p_rollout_recorder_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "rollouts.h5").string();
  pipeline::RolloutRecorder recorder(path, R"({"task": "pour"})");
  for (const int i : {2, 0, 3, 1}) recorder.Add(i, Tiny(100 + i));
  recorder.Finish(4);
  const DemosFile f = ReadDemos(path);
  ASSERT_EQ(f.demos.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.demos[i].seed, 100 + i);
  EXPECT_FALSE(fs::exists(path + ".partial"));
  fs::remove_all(dir);
}

TEST(RolloutRecorder, RefusesToFinishWithARolloutMissing) {
  const fs::path dir = fs::temp_directory_path() / "g2p_rollout_recorder_missing";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "rollouts.h5").string();
  pipeline::RolloutRecorder recorder(path, R"({"task": "pour"})");
  recorder.Add(0, Tiny(0));
  recorder.Add(2, Tiny(2));
  EXPECT_THROW(recorder.Finish(3), Error);
  EXPECT_FALSE(fs::exists(path));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace g2p
