// ACT beyond the conformance suite (which holds the methods, resumption and checkpoints of every
// learner): the privileged-state diagnostic and pose targets.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "core/io/safetensors.h"
#include "learners/act/act.h"
#include "tests/testing/learners.h"
#include "tests/testing/errors.h"

namespace g2p::act {
namespace {

namespace fs = std::filesystem;

std::string Temp(const std::string& name) {
  return testing::ScratchPath("act", name);
}

learners::TrainSet TinySet() {
  return testing::TinyTrainSet(2);
}

std::unique_ptr<ActLearner> Small(const std::string& method, int64_t steps = 6) {
  auto l = std::make_unique<ActLearner>();
  testing::SetKeys(*l, {{"steps", std::to_string(steps)},
                        {"batch", "4"},
                        {"d_model", "32"},
                        {"feedforward", "64"},
                        {"heads", "4"},
                        {"encoder_layers", "1"},
                        {"warmup", "1"},
                        {"method", method},
                        {"save_every", "3"}});
  return l;
}

TEST(Act, ThePrivilegedStateDiagnosticTrainsAndActsOnStates) {
  auto l = Small("target_only", 4);
  l->config().Set("privileged_state", "true");
  const learners::TrainSet s = TinySet();
  l->Train(s, {Temp("privileged"), 0, {}});
  EXPECT_TRUE(l->privileged());
  EXPECT_EQ(l->config().Get("state_dim"), "5") << "the demos' state width";
  const learners::Frame with = learners::FrameFromDemo(s.demos[0], 3, s.instruction, true);
  learners::Frame other = with;
  other.privileged_state[0] += 10;
  EXPECT_NE(l->NewPolicy(0)->Act(with), l->NewPolicy(0)->Act(other)) << "the state is an input";
  const learners::Frame without = learners::FrameFromDemo(s.demos[0], 3, s.instruction);
  EXPECT_NE(testing::ErrorOf([&] { l->NewPolicy(0)->Act(without); }).find("state values"), std::string::npos);
  auto scratch = Small("scratch");
  scratch->config().Set("privileged_state", "true");
  EXPECT_NE(testing::ErrorOf([&] { scratch->Train(s, {Temp("privileged_scratch"), 0, {}}); }).find("diagnostic"),
            std::string::npos);
}

// Pose targets: the chunk holds where the hand should be; the command sent is the Δ from where
// it is now, in action units, clipped to ±1; the gripper passes through. Checked against the
// arm's own arithmetic: a target made from a recorded Δ at the recorded pose commands that Δ.
TEST(Act, PoseTargetsAreCommandedAsTheDeltaFromTheHand) {
  auto l = Small("target_only", 3);
  ASSERT_EQ(l->config().Get("pose_targets"), "true");
  const learners::TrainSet s = TinySet();
  l->Train(s, {Temp("targets"), 0, {}});
  const learners::PoseTargets targets = l->pose_targets();
  learners::Frame f = learners::FrameFromDemo(s.demos[0], 5, s.instruction);
  const Action recorded = {0.3, -0.2, 0.1, 0.2, -0.1, 0.4, 1};
  const Action back = targets.ToCommand(targets.ToTarget(recorded, f.ee_pos, f.ee_ori), f.ee_pos, f.ee_ori);
  for (int k = 0; k < kActionDim; ++k) EXPECT_NEAR(back[k], recorded[k], 1e-9) << k;
  for (double shift : {0.0, 0.01, 0.3}) {  // 0.3 m away: the position command saturates
    f.ee_pos[1] = s.demos[0].ee_pos[5 * 3 + 1] + shift;
    const std::vector<Action> chunk = l->PredictChunk(f);
    const Action a = l->NewPolicy(0)->Act(f);
    EXPECT_EQ(a, targets.ToCommand(chunk[0], f.ee_pos, f.ee_ori));
    EXPECT_NEAR(a[1], std::clamp((chunk[0][1] - f.ee_pos[1]) / 0.05, -1.0, 1.0), 1e-9) << shift;
    EXPECT_EQ(a[6], chunk[0][6]);
  }
  auto delta = Small("target_only", 3);
  delta->config().Set("pose_targets", "false");
  delta->Train(s, {Temp("deltas"), 0, {}});
  EXPECT_EQ(delta->NewPolicy(0)->Act(f), delta->PredictChunk(f)[0]) << "off: the chunk is the command";
}

}  // namespace
}  // namespace g2p::act
