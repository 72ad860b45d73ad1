// ACT beyond the conformance suite: the behaviour-cloning loss reaches the affordance heads
// through the readout (their weights move under ours and scratch, not when frozen); method
// checks; exact resumption of a killed training run.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>

#include "core/io/safetensors.h"
#include "learners/act/act.h"
#include "tests/testing/demos.h"
#include "tests/testing/errors.h"

namespace g2p::act {
namespace {

namespace fs = std::filesystem;

std::string Temp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("g2p_act_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

learners::TrainSet TinySet() {
  learners::TrainSet s;
  s.task = "bowl_on_plate";
  s.instruction = "put the bowl on the plate";
  s.demos = testing::SmallDemos(2, 16, 16).demos;
  return s;
}

std::unique_ptr<ActLearner> Small(const std::string& method, int64_t steps = 6) {
  auto l = std::make_unique<ActLearner>();
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"steps", std::to_string(steps)}, {"batch", "4"}, {"d_model", "32"}, {"feedforward", "64"},
           {"heads", "4"}, {"encoder_layers", "1"}, {"warmup", "1"}, {"method", method}, {"save_every", "3"}})
    l->config().Set(k, v);
  return l;
}

// Pre-trained heads for method ours: any heads checkpoint of the embedded backbone's width.
std::string HeadsCheckpoint() {
  Rng rng(42);
  affordance::AffordanceHeads heads(kEmbeddedChannels, rng);
  const std::string path = Temp("heads.safetensors");
  SaveModule(heads, path);
  return path;
}

std::map<std::string, Tensor> Heads(ActLearner& l) {
  return l.model().injection()->heads().State();
}

bool Same(const std::map<std::string, Tensor>& a, const std::map<std::string, Tensor>& b) {
  for (const auto& [k, v] : a)
    if (v.ToVector() != b.at(k).ToVector()) return false;
  return true;
}

TEST(Act, BehaviourCloningFineTunesTheHeadsUnlessFrozen) {
  const std::string ckpt = HeadsCheckpoint();
  const auto pretrained = LoadSafetensors(ckpt).tensors;
  for (const bool freeze : {false, true}) {
    auto l = Small("ours");
    l->config().Set("affordance.checkpoint", ckpt);
    l->config().Set("affordance.freeze", freeze ? "true" : "false");
    l->Train(TinySet(), {Temp(freeze ? "frozen" : "ours"), 0, {}});
    EXPECT_EQ(Same(Heads(*l), pretrained), freeze) << (freeze ? "frozen heads moved" : "ours left the heads as loaded");
  }
  // Scratch: the heads start random and move; with their learning rate at 0 they do not.
  std::map<std::string, Tensor> moved, still;
  for (const char* scale : {"0.1", "0"}) {
    auto l = Small("scratch");
    l->config().Set("affordance.lr_scale", scale);
    l->Train(TinySet(), {Temp(std::string("scratch") + scale), 0, {}});
    (std::string(scale) == "0" ? still : moved) = Heads(*l);
  }
  EXPECT_FALSE(Same(moved, still));
}

TEST(Act, OursWithoutPretrainedHeadsIsRefused) {
  auto l = Small("ours");
  EXPECT_EQ(testing::ErrorOf([&] { l->Train(TinySet(), {Temp("none"), 0, {}}); }),
            "act method 'ours' needs affordance.checkpoint (pre-trained heads from g2p pretrain)");
  EXPECT_NE(testing::ErrorOf([&] { l->config().Set("method", "ourz"); l->Train(TinySet(), {Temp("x"), 0, {}}); })
                .find("did you mean 'ours'"),
            std::string::npos);
}

TEST(Act, AKilledRunResumesBitForBit) {
  const learners::TrainSet s = TinySet();
  auto straight = Small("target_only", 9);
  straight->Train(s, {Temp("straight"), 2, {}});
  auto killed = Small("target_only", 9);
  learners::TrainOptions o{Temp("killed"), 2, [](const learners::TrainProgress& p) {
                             if (p.step == 7) throw std::runtime_error("killed");  // last checkpoint at 6
                           }};
  EXPECT_THROW(killed->Train(s, o), std::runtime_error);
  auto resumed = Small("target_only", 9);
  resumed->Train(s, {Temp("killed"), 2, {}});
  const auto a = LoadSafetensors(Temp("straight") + "/last.safetensors").tensors;
  const auto b = LoadSafetensors(Temp("killed") + "/last.safetensors").tensors;
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [k, v] : a) EXPECT_EQ(v.ToVector(), b.at(k).ToVector()) << k;
  // Another run into the same directory is refused, naming what differs.
  auto other = Small("target_only", 9);
  other->config().Set("lr", "0.5");
  const std::string e = testing::ErrorOf([&] { other->Train(s, {Temp("killed"), 2, {}}); });
  EXPECT_NE(e.find("lr: 0.5 here, 0.0002 there"), std::string::npos) << e;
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
