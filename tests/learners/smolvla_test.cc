// The SmolVLA-like learner beyond the conformance suite: the vocabulary, the flow-matching time
// distribution, the attention structure SmolVLA's masks define (actions causal among
// themselves, image and language blind to the state, language padding invisible), the prefix
// cache, keys it cannot run refused by name, and an instruction that decides what the policy does.
#include <gtest/gtest.h>

#include <cmath>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "learners/smolvla/smolvla.h"
#include "tests/testing/errors.h"
#include "tests/testing/learners.h"
#include "tests/testing/tensors.h"

namespace g2p::smolvla {
namespace {

using testing::ErrorOf;
using testing::RandomTensor;

TEST(Vocabulary, LowerCasedWordsSortedAfterPadAndUnknown) {
  EXPECT_EQ(Words("Put the BOWL on-the plate."), (std::vector<std::string>{"put", "the", "bowl", "on", "the", "plate"}));
  const Vocabulary v = Vocabulary::Build({"put the bowl on the plate", "open the drawer"});
  EXPECT_EQ(v.Text(), "bowl drawer on open plate put the");
  EXPECT_EQ(v.size(), 9);
  EXPECT_EQ(v.Encode("Put the cup"), (std::vector<int64_t>{7, 8, kUnknownId}));
  EXPECT_EQ(Vocabulary::FromText(v.Text()).Encode("open the drawer"), v.Encode("open the drawer"));
  EXPECT_TRUE(v.Encode("").empty());
}

// Beta(1.5, 1) has mean 0.6 and variance 1.5 / (2.5² · 3.5); scaled by 0.999 and shifted 0.001.
TEST(FlowTime, IsSmolVlasScaledBetaOneAndAHalfOne) {
  EXPECT_DOUBLE_EQ(FlowTime(0.0), 0.001);
  EXPECT_DOUBLE_EQ(FlowTime(1.0), 1.0);
  Rng rng(5);
  double sum = 0, sq = 0;
  const int n = 40000;
  for (int i = 0; i < n; ++i) {
    const double t = FlowTime(rng.Uniform());
    sum += t;
    sq += t * t;
  }
  const double mean = sum / n, var = sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.6 * 0.999 + 0.001, 0.005);
  EXPECT_NEAR(var, 1.5 / (6.25 * 3.5) * 0.999 * 0.999, 0.003);
}

VlaShape TinyShape() {
  VlaShape s;
  s.channels = 4;
  s.image_tokens = 3;
  s.keypoints = 0;
  s.vocabulary = 6;
  s.width = 16;
  s.heads = 2;
  s.layers = 3;
  s.chunk = 5;
  s.state_dim = 4;
  s.action_dim = 3;
  return s;
}

VlaBatch TinyBatch(const std::vector<std::vector<int64_t>>& words, uint64_t seed) {
  const int64_t n = static_cast<int64_t>(words.size());
  VlaBatch b;
  b.tokens = RandomTensor({n, 3, 4}, seed, -1, 1);
  b.state = RandomTensor({n, 4}, seed + 1, -1, 1);
  b.words = words;
  return b;
}

// Row `sample`, chunk steps [from, to) of a [B, H, A] tensor.
std::vector<float> Rows(const Tensor& t, int64_t sample, int64_t from, int64_t to) {
  const int64_t h = t.size(1), a = t.size(2);
  return {t.data() + (sample * h + from) * a, t.data() + (sample * h + to) * a};
}

TEST(VlaModel, ActionsAttendCausallyAmongThemselves) {
  Rng rng(1);
  const VlaModel m(TinyShape(), rng);
  const VlaBatch b = TinyBatch({{2, 3, 4}, {5}}, 10);
  const VlaPrefix p = m.Prefix(b);
  Tensor x = RandomTensor({2, 5, 3}, 12, -1, 1);
  const Tensor v1 = m.Velocity(p, Constant(x), {0.3, 0.7}).value();
  x.data()[(0 * 5 + 3) * 3 + 1] += 0.5f;  // sample 0, chunk step 3
  const Tensor v2 = m.Velocity(p, Constant(x), {0.3, 0.7}).value();
  EXPECT_EQ(Rows(v1, 0, 0, 3), Rows(v2, 0, 0, 3)) << "an earlier action saw a later one";
  EXPECT_NE(Rows(v1, 0, 3, 5), Rows(v2, 0, 3, 5));
  EXPECT_EQ(Rows(v1, 1, 0, 5), Rows(v2, 1, 0, 5)) << "samples mixed";
}

TEST(VlaModel, ImageAndLanguageTokensAreBlindToTheState) {
  Rng rng(2);
  const VlaModel m(TinyShape(), rng);
  VlaBatch b = TinyBatch({{2, 3}}, 20);
  const VlaPrefix p1 = m.Prefix(b);
  b.state.data()[0] += 1.0f;
  const VlaPrefix p2 = m.Prefix(b);
  const int64_t prefix = 3 + 2 + 1, width = 16;
  for (int64_t l = 0; l < 3; ++l) {
    const Tensor k1 = p1.keys[l].value().Contiguous(), k2 = p2.keys[l].value().Contiguous();
    ASSERT_EQ(k1.size(1), prefix);
    EXPECT_TRUE(std::equal(k1.data(), k1.data() + 5 * width, k2.data())) << "layer " << l;
    EXPECT_FALSE(std::equal(k1.data() + 5 * width, k1.data() + prefix * width, k2.data() + 5 * width)) << l;
  }
}

// A shorter instruction padded in a batch acts as it does alone: padding is masked out and
// positions count real tokens only.
TEST(VlaModel, LanguagePaddingIsInvisible) {
  Rng rng(3);
  const VlaModel m(TinyShape(), rng);
  const VlaBatch both = TinyBatch({{2, 3, 4}, {5}}, 30);
  VlaBatch alone;
  alone.tokens = Slice(Var(both.tokens), 0, 1, 2).value().Contiguous();
  alone.state = Slice(Var(both.state), 0, 1, 2).value().Contiguous();
  alone.words = {{5}};
  const Tensor x = RandomTensor({2, 5, 3}, 31, -1, 1);
  const Tensor x1 = Slice(Var(x), 0, 1, 2).value().Contiguous();
  const Tensor v_both = m.Velocity(m.Prefix(both), Constant(x), {0.5, 0.25}).value();
  const Tensor v_alone = m.Velocity(m.Prefix(alone), Constant(x1), {0.25}).value();
  EXPECT_TRUE(testing::AllClose(Slice(Var(v_both), 0, 1, 2).value().Contiguous(), v_alone, 1e-5));
}

TEST(VlaModel, TheCachedPrefixSamplesAsRecomputingItEveryStep) {
  Rng rng(4);
  const VlaModel m(TinyShape(), rng);
  const VlaBatch b = TinyBatch({{2, 5}}, 40);
  const Tensor noise = RandomTensor({1, 5, 3}, 41, -1, 1);
  const Tensor cached = m.Sample(b, noise, 4, true), again = m.Sample(b, noise, 4, false);
  EXPECT_EQ(cached.ToVector(), again.ToVector());
  EXPECT_NE(cached.ToVector(), noise.ToVector());
}

TEST(SmolVlaConfig, KeysItCannotRunAreRefusedByName) {
  const auto refused = [](const std::string& key, const std::string& value) {
    SmolVlaLearner l;
    l.config().Set(key, value);
    return ErrorOf([&] { l.Train(testing::TinyTrainSet(1), {testing::ScratchPath("smolvla", "refused"), 0, {}}); });
  };
  EXPECT_NE(refused("width", "30").find("'width' (30) must be a multiple of 2 · heads (8)"), std::string::npos);
  EXPECT_NE(refused("n_action_steps", "51").find("'n_action_steps' must be in [1, chunk = 50]"), std::string::npos);
  EXPECT_NE(refused("max_state_dim", "4").find("'max_state_dim' must hold the proprio"), std::string::npos);
  EXPECT_NE(refused("expert_width", "0.01").find("'expert_width'"), std::string::npos);
  EXPECT_NE(refused("noise_scale", "-1").find("'noise_scale' must be 0 or positive"), std::string::npos);
}

// A VLA small enough for a unit test: 32 wide, 2 layers, no keypoint tokens, chunks of 8 executed whole.
void SetTiny(SmolVlaLearner& l) {
  testing::SetKeys(l, {{"width", "32"}, {"layers", "2"}, {"keypoints", "0"}, {"chunk", "8"}, {"n_action_steps", "8"}});
}

// noise_scale is the sampling's temperature: at 0 a chunk no longer depends on the draws (two
// generators, one chunk), at 1 it does; it is an inference key left out of the canonical text at
// its default, so every stored evaluation keeps its hash.
TEST(SmolVlaLearner, NoiseScaleZeroIntegratesOneChunkFromTheNoisesCentre) {
  SmolVlaLearner l;
  SetTiny(l);
  testing::SetKeys(l, {{"steps", "3"}, {"batch", "4"}});
  const learners::TrainSet s = testing::TinyTrainSet(2);
  l.Train(s, {testing::ScratchPath("smolvla", "noise_scale"), 0, {}});
  EXPECT_EQ(l.config().Canonical().find("noise_scale"), std::string::npos);
  const learners::Frame frame = learners::FrameFromDemo(s.demos[0], 2, s.instruction);
  const auto chunk = [&](uint64_t seed) {
    Rng rng(seed);
    return l.PredictChunk(frame, rng);
  };
  EXPECT_NE(chunk(1), chunk(2));
  l.SetInferenceKeys({{"noise_scale", "0", ""}});
  EXPECT_NE(l.config().Canonical().find("noise_scale=0\n"), std::string::npos);
  EXPECT_EQ(chunk(1), chunk(2));
}

// Two instructions over the same frames with opposite actions: the instruction alone decides
// which way the policy moves, and swapping it swaps the direction (also after save and load,
// which must restore the vocabulary).
TEST(SmolVlaLearner, TheInstructionDecidesWhereThePolicyGoes) {
  learners::TrainSet s = testing::TinyTrainSet(4);
  s.instructions = {"move left", "move right", "move left", "move right"};
  for (size_t d = 0; d < s.demos.size(); ++d) {
    Demo& demo = s.demos[d];
    demo.agentview_rgb = s.demos[0].agentview_rgb;
    demo.eye_in_hand_rgb = s.demos[0].eye_in_hand_rgb;
    demo.ee_pos = s.demos[0].ee_pos;
    demo.joint_states = s.demos[0].joint_states;
    for (int64_t t = 0; t < demo.steps; ++t)
      for (int k = 0; k < kActionDim; ++k) demo.actions[t * kActionDim + k] = k == 0 ? (d % 2 ? 0.5 : -0.5) : 0.0;
  }
  SmolVlaLearner l;
  SetTiny(l);
  testing::SetKeys(l, {{"steps", "200"}, {"batch", "16"}, {"lr", "1e-3"}, {"warmup", "10"}, {"pose_targets", "false"}});
  l.Train(s, {testing::ScratchPath("smolvla", "instruction"), 0, {}});
  EXPECT_EQ(l.config().Get("vocabulary"), "left move right");
  const std::string path = testing::ScratchPath("smolvla", "instruction.safetensors");
  l.Save(path);
  SmolVlaLearner loaded;
  loaded.Load(path);
  const auto mean_x = [&](const SmolVlaLearner& learner, const std::string& instruction) {
    Rng rng(9);
    double x = 0;
    for (const Action& a : learner.PredictChunk(learners::FrameFromDemo(s.demos[0], 3, instruction), rng)) x += a[0];
    return x / 8;
  };
  for (const SmolVlaLearner* learner : {&l, &loaded}) {
    const double left = mean_x(*learner, "move left"), right = mean_x(*learner, "move right");
    EXPECT_LT(left, -0.1);
    EXPECT_GT(right, 0.1);
    EXPECT_GT(right - left, 0.4) << "the demos' actions are ±0.5";
  }
}

}  // namespace
}  // namespace g2p::smolvla
