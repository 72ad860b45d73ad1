// Diffusion Policy beyond the conformance suite: the noise schedule against the closed form of
// its cosine ᾱ, the samplers recover x₀ from an oracle ε, the UNet's names and shapes are the
// original's, the policy executes each sampled sequence from the current step, the EMA acts, the
// feature-map shift augments training, and configurations the UNet cannot run are refused by key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <numeric>

#include <nlohmann/json.hpp>

#include "core/io/safetensors.h"
#include "core/random/rng.h"
#include "learners/diffusion/diffusion.h"
#include "tests/testing/errors.h"
#include "tests/testing/learners.h"

namespace g2p::diffusion {
namespace {

namespace fs = std::filesystem;

std::string Temp(const std::string& name) {
  return testing::ScratchPath("diffusion", name);
}

// ᾱ_t = ∏_{i≤t} (1 − β_i) telescopes to ᾱ((t+1)/T)/ᾱ(0) while no β is capped: the schedule's
// product checked against the cosine it was made from.
TEST(NoiseSchedule, SquaredCosCapV2MatchesTheClosedForm) {
  const NoiseSchedule s(100);
  const auto cosine = [](double x) {
    return std::pow(std::cos((x + 0.008) / 1.008 * std::numbers::pi / 2), 2);
  };
  for (int64_t t = 0; t < 99; ++t) EXPECT_NEAR(s.alpha_cumprod(t), cosine((t + 1) / 100.0) / cosine(0), 1e-12) << t;
  EXPECT_DOUBLE_EQ(s.beta(99), 0.999) << "the last β is capped (ᾱ(1) = 0)";
  EXPECT_NEAR(s.alpha_cumprod(99), s.alpha_cumprod(98) * 0.001, 1e-15);
  EXPECT_LT(s.beta(0), s.beta(50)) << "noise grows along the chain";
}

TEST(NoiseSchedule, DdimTimestepsAreLeadingSpaced) {
  const NoiseSchedule s(100);
  EXPECT_EQ(s.DdimTimesteps(8), (std::vector<int64_t>{84, 72, 60, 48, 36, 24, 12, 0}));
  EXPECT_EQ(s.DdimTimesteps(10), (std::vector<int64_t>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0}));
}

// With the true ε of x_t = √ᾱ_t·x₀ + √(1−ᾱ_t)·ε the DDIM chain stays on that x₀'s trajectory and
// ends at x₀; the DDPM chain's last step (t = 0, no noise) returns x₀ exactly too.
TEST(NoiseSchedule, SamplersRecoverTheSampleFromAnOracleNoise) {
  const NoiseSchedule s(100);
  Tensor x0 = Tensor::Empty({1, 16, 7});
  Rng rng(3);
  rng.FillUniform(x0, -0.9, 0.9);
  const auto oracle = [&](const Tensor& x, int64_t t) {
    Tensor eps = Tensor::Empty(x.shape());
    for (int64_t j = 0; j < x.numel(); ++j)
      eps.data()[j] = static_cast<float>((x.data()[j] - std::sqrt(s.alpha_cumprod(t)) * x0.data()[j]) /
                                         std::sqrt(1 - s.alpha_cumprod(t)));
    return eps;
  };
  Tensor x = Tensor::Empty(x0.shape());
  rng.FillNormal(x, 0.0, 1.0);
  for (int64_t t : s.DdimTimesteps(8)) x = s.DdimStep(oracle(x, t), t, 12, x);
  for (int64_t j = 0; j < x.numel(); ++j) ASSERT_NEAR(x.data()[j], x0.data()[j], 1e-4) << j;
  Tensor y = Tensor::Empty(x0.shape());
  rng.FillNormal(y, 0.0, 1.0);
  for (int64_t t = 99; t >= 0; --t) y = s.DdpmStep(oracle(y, t), t, y, {&rng});
  for (int64_t j = 0; j < y.numel(); ++j) ASSERT_NEAR(y.data()[j], x0.data()[j], 1e-4) << j;
}

TEST(Unet, HasTheOriginalsNamesAndShapes) {
  Rng rng(0);
  UnetShape shape;
  shape.global_cond_dim = 10;
  const ConditionalUnet1D unet(shape, rng);
  std::map<std::string, Shape> names;
  for (const auto& [name, p] : unet.NamedParameters()) names[name] = p.shape();
  const std::vector<std::pair<std::string, Shape>> expected = {
      {"diffusion_step_encoder.1.weight", {512, 128}},
      {"diffusion_step_encoder.3.weight", {128, 512}},
      {"down_modules.0.0.blocks.0.block.0.weight", {64, 7, 5}},
      {"down_modules.0.0.blocks.0.block.1.weight", {64}},
      {"down_modules.0.0.cond_encoder.1.weight", {128, 138}},
      {"down_modules.0.0.residual_conv.weight", {64, 7, 1}},
      {"down_modules.0.2.conv.weight", {64, 64, 3}},
      {"down_modules.2.1.blocks.1.block.0.weight", {256, 256, 5}},
      {"mid_modules.1.cond_encoder.1.bias", {512}},
      {"up_modules.0.0.blocks.0.block.0.weight", {128, 512, 5}},
      {"up_modules.0.2.conv.weight", {128, 128, 4}},
      {"up_modules.1.0.residual_conv.weight", {64, 256, 1}},
      {"up_modules.1.2.conv.weight", {64, 64, 4}},
      {"final_conv.0.block.0.weight", {64, 64, 5}},
      {"final_conv.1.weight", {7, 64, 1}},
  };
  for (const auto& [name, s] : expected) {
    ASSERT_TRUE(names.count(name)) << name;
    EXPECT_EQ(names[name], s) << name;
  }
  EXPECT_FALSE(names.count("down_modules.2.2.conv.weight")) << "the last level does not downsample";
  EXPECT_FALSE(names.count("up_modules.2.0.blocks.0.block.0.weight")) << "two up levels for three down";
  Tensor x = Tensor::Empty({2, 16, 7}), c = Tensor::Empty({2, 10});
  rng.FillNormal(x, 0.0, 1.0);
  rng.FillNormal(c, 0.0, 1.0);
  EXPECT_EQ(unet(Var(x), {3, 70}, Var(c)).shape(), (Shape{2, 16, 7}));
  // Inference binds the conditioning once; the split FiLM (step columns + a constant) gives the
  // full network's ε̂.
  const Tensor x1 = x.Slice(0, 1, 2).Contiguous(), c1 = c.Slice(0, 1, 2).Contiguous();
  const Tensor full = unet(Var(x1), {70}, Var(c1)).value().Contiguous();
  const Tensor bound = unet(Var(x1), 70, unet.Bind(Var(c1))).value().Contiguous();
  for (int64_t i = 0; i < full.numel(); ++i) EXPECT_NEAR(bound.data()[i], full.data()[i], 1e-5) << i;
}

learners::TrainSet TinySet() {
  return testing::TinyTrainSet(2);
}

std::unique_ptr<DiffusionLearner> Small(int64_t steps = 4) {
  auto l = std::make_unique<DiffusionLearner>();
  testing::SetKeys(*l, {{"steps", std::to_string(steps)},
                        {"batch", "4"},
                        {"down_dims", "16,32"},
                        {"warmup", "1"},
                        {"save_every", "100"}});
  return l;
}

// The first action of a rollout is the sequence sampled for [f₀, f₀] (the first frame repeated)
// at index n_obs − 1, commanded as the Δ to that pose target; the next n_action_steps − 1 follow
// from the same sequence without sampling again.
TEST(DiffusionPolicy, ExecutesEachSequenceFromTheCurrentStep) {
  auto l = Small();
  const learners::TrainSet s = TinySet();
  l->Train(s, {Temp("exec"), 0, {}});
  const learners::PoseTargets targets = l->pose_targets();
  std::vector<learners::Frame> frames;
  for (int t = 0; t < 9; ++t) frames.push_back(learners::FrameFromDemo(s.demos[0], t, s.instruction));
  Rng rng(5, 7);  // the policy's sampling stream for seed 5
  const std::vector<Action> seq = l->PredictSequence({frames[0], frames[0]}, rng);
  auto policy = l->NewPolicy(5);
  for (int t = 0; t < 8; ++t)
    EXPECT_EQ(policy->Act(frames[t]), targets.ToCommand(seq[1 + t], frames[t].ee_pos, frames[t].ee_ori)) << t;
  const std::vector<Action> next = l->PredictSequence({frames[7], frames[8]}, rng);
  EXPECT_EQ(policy->Act(frames[8]), targets.ToCommand(next[1], frames[8].ee_pos, frames[8].ee_ori));
}

// Several histories sampled in one batch, each from its own rng, give each one's sequence as it
// is sampled alone (the batched products round differently: a tolerance, not equality), under
// either sampler; DDPM draws its per-step noise from each row's rng too.
TEST(DiffusionPolicy, SequencesSampledTogetherAreEachSampledAlone) {
  auto l = Small();
  const learners::TrainSet s = TinySet();
  l->Train(s, {Temp("together"), 0, {}});
  std::vector<std::vector<learners::Frame>> histories;
  for (int t : {0, 3, 6})
    histories.push_back({learners::FrameFromDemo(s.demos[t % 2], t, s.instruction),
                         learners::FrameFromDemo(s.demos[t % 2], t + 1, s.instruction)});
  for (const char* sampler : {"ddim", "ddpm"}) {
    l->SetInferenceKeys({{"sampler", sampler, "test"}});
    std::vector<Rng> together = {Rng(1, 7), Rng(2, 7), Rng(3, 7)}, alone = together;
    std::vector<Rng*> rows = {&together[0], &together[1], &together[2]};
    std::vector<learners::Readout> readouts;
    const auto batched = l->PredictSequences(histories, rows, &readouts);
    ASSERT_EQ(batched.size(), 3u);
    ASSERT_EQ(readouts.size(), 3u);
    double worst = 0;
    for (size_t b = 0; b < 3; ++b) {
      const std::vector<Action> one = l->PredictSequence(histories[b], alone[b]);
      ASSERT_EQ(one.size(), batched[b].size());
      for (size_t k = 0; k < one.size(); ++k)
        for (int j = 0; j < kActionDim; ++j) worst = std::max(worst, std::abs(one[k][j] - batched[b][k][j]));
      EXPECT_EQ(alone[b].NextU64(), together[b].NextU64()) << sampler << ": row " << b << " drew other noise";
    }
    EXPECT_LT(worst, 1e-4) << sampler;
    // Distinct rngs give distinct sequences: the rows are not one sample repeated.
    EXPECT_NE(batched[0][0], batched[1][0]) << sampler;
  }
}

// Policies acting together (one batched sampling when their sequences are due) act as each acts
// alone, over steps that cross a sequence boundary.
TEST(DiffusionPolicy, PoliciesActingTogetherActAsEachAlone) {
  auto l = Small();
  const learners::TrainSet s = TinySet();
  l->Train(s, {Temp("act_together"), 0, {}});
  std::vector<std::unique_ptr<learners::Policy>> together, alone;
  for (uint64_t seed : {11, 12}) {
    together.push_back(l->NewPolicy(seed));
    alone.push_back(l->NewPolicy(seed));
  }
  for (int t = 0; t < 12; ++t) {
    const std::vector<learners::Frame> frames = {learners::FrameFromDemo(s.demos[0], t, s.instruction),
                                                 learners::FrameFromDemo(s.demos[1], t, s.instruction)};
    const std::vector<Action> acts = l->ActTogether({together[0].get(), together[1].get()}, frames);
    for (size_t i = 0; i < 2; ++i) {
      const Action a = alone[i]->Act(frames[i]);
      for (int j = 0; j < kActionDim; ++j) EXPECT_NEAR(acts[i][j], a[j], 1e-4) << "step " << t << " policy " << i;
    }
  }
}

// The checkpoint's acting weights ("model.") are the EMA of the trained ones ("trained." in the
// resumable checkpoint); with ema off they are the trained weights themselves.
TEST(DiffusionPolicy, TheEmaOfTheWeightsActs) {
  const learners::TrainSet s = TinySet();
  for (const bool ema : {true, false}) {
    auto l = Small(6);
    l->config().Set("ema", ema ? "true" : "false");
    const std::string dir = Temp(ema ? "ema" : "no_ema");
    l->Train(s, {dir, 0, {}});
    l->Save(dir + "/policy.safetensors");
    const auto last = LoadSafetensors(dir + "/last.safetensors").tensors;
    const auto policy = LoadSafetensors(dir + "/policy.safetensors").tensors;
    const std::string unet = "model.final_conv.1.weight", acting = "model." + unet, trained = "trained." + unet;
    ASSERT_TRUE(last.count(trained) && policy.count(acting));
    EXPECT_EQ(policy.at(acting).ToVector() == last.at(trained).ToVector(), !ema) << "ema " << ema;
    EXPECT_EQ(policy.at(acting).ToVector(), last.at(acting).ToVector());
  }
}

// Saves l's policy in dir, expects a learner loaded from it to sample the same sequence for
// `history`, and returns the checkpoint's tensors.
std::map<std::string, Tensor> SavedAndReloaded(const DiffusionLearner& l, const std::string& dir,
                                               const std::vector<learners::Frame>& history) {
  l.Save(dir + "/policy.safetensors");
  DiffusionLearner loaded;
  loaded.Load(dir + "/policy.safetensors");
  Rng a(2, 7), b(2, 7);
  EXPECT_EQ(l.PredictSequence(history, a), loaded.PredictSequence(history, b));
  return LoadSafetensors(dir + "/policy.safetensors").tensors;
}

// The privileged diagnostic conditions on the frames' states instead of the cameras: the state is
// an input, a frame without one is refused, it survives save/load, and it is target_only's only.
TEST(DiffusionPolicy, ThePrivilegedStateDiagnosticTrainsAndActsOnStates) {
  auto l = Small();
  l->config().Set("privileged_state", "true");
  const learners::TrainSet s = TinySet();
  const std::string dir = Temp("privileged");
  l->Train(s, {dir, 0, {}});
  EXPECT_TRUE(l->privileged());
  EXPECT_EQ(l->config().Get("state_dim"), "5") << "the demos' state width";
  const learners::Frame with = learners::FrameFromDemo(s.demos[0], 3, s.instruction, true);
  learners::Frame other = with;
  other.privileged_state[0] += 10;
  Rng a(1, 7), b(1, 7);
  EXPECT_NE(l->PredictSequence({with, with}, a), l->PredictSequence({with, other}, b)) << "the state is an input";
  const learners::Frame without = learners::FrameFromDemo(s.demos[0], 3, s.instruction);
  EXPECT_NE(testing::ErrorOf([&] { l->NewPolicy(0)->Act(without); }).find("state values"), std::string::npos);
  EXPECT_TRUE(SavedAndReloaded(*l, dir, {with, other}).count("state_normalizer.mean"));
  auto scratch = Small();
  scratch->config().Set("method", "scratch");
  scratch->config().Set("privileged_state", "true");
  EXPECT_NE(testing::ErrorOf([&] { scratch->Train(s, {Temp("privileged_scratch"), 0, {}}); }).find("diagnostic"),
            std::string::npos);
}

// The auxiliary state loss trains a linear head from the cameras' features of the current frame
// to its simulator state: the term is logged and falls, the head is saved, and the policy still
// acts on frames without a state (the state is a label, not an input). Off, it is no part of a
// run's identity; with the privileged diagnostic (no cameras) it is refused.
TEST(DiffusionPolicy, TheAuxiliaryStateLossTeachesTheCamerasTheStateAndActsWithoutIt) {
  learners::TrainSet s = TinySet();
  // A state the cameras show: each frame a uniform grey whose level the state holds.
  for (size_t i = 0; i < s.demos.size(); ++i) {
    Demo& d = s.demos[i];
    const int64_t pixels = static_cast<int64_t>(d.agentview_rgb.size()) / d.steps;
    for (int64_t t = 0; t < d.steps; ++t) {
      const auto level = static_cast<uint8_t>(20 + 13 * ((3 * t + static_cast<int64_t>(i)) % 17));
      std::fill_n(d.agentview_rgb.begin() + t * pixels, pixels, level);
      std::fill_n(d.eye_in_hand_rgb.begin() + t * pixels, pixels, level);
      for (int k = 0; k < 5; ++k) d.states[t * 5 + k] = level / 255.0 + 0.1 * k;
    }
  }
  auto l = Small(60);
  EXPECT_EQ(l->config().Canonical(ConfigSchema::Part::kTraining).find("aux_state_weight"), std::string::npos);
  l->config().Set("aux_state_weight", "1");
  l->config().Set("lr", "3e-3");  // sixty steps at the default 1e-4 barely move the head
  const std::string dir = Temp("aux_state");
  l->Train(s, {dir, 0, {}});
  EXPECT_FALSE(l->privileged()) << "rollouts give it observations only";
  std::vector<double> aux;
  std::ifstream log(dir + "/train.jsonl");
  for (std::string line; std::getline(log, line);) aux.push_back(nlohmann::json::parse(line).at("aux_state"));
  ASSERT_EQ(aux.size(), 60u);
  const auto mean_of = [&](size_t from) {
    return std::accumulate(aux.begin() + from, aux.begin() + from + 15, 0.0) / 15;
  };
  EXPECT_LT(mean_of(45), 0.2 * mean_of(0)) << "the head learns the state from the features";
  const learners::Frame without = learners::FrameFromDemo(s.demos[0], 3, s.instruction);
  EXPECT_EQ(l->NewPolicy(0)->Act(without).size(), 7u);
  const auto saved = SavedAndReloaded(*l, dir, {without, without});
  EXPECT_EQ(saved.at("model.aux_state.weight").shape(), (Shape{5, 2 * 64}));
  EXPECT_TRUE(saved.count("state_normalizer.mean"));
  auto both = Small();
  both->config().Set("aux_state_weight", "1");
  both->config().Set("privileged_state", "true");
  EXPECT_EQ(testing::ErrorOf([&] {
              both->Train(s, {Temp("aux_privileged"), 0, {}});
            }),
            "diffusion key 'aux_state_weight' asks the cameras for the state; 'privileged_state' has no cameras");
}

// A key added after stores held runs, trained at its default ("0", out of the run's identity)
// and at `value` (in it): the final conv's weights of each short training, and the refusal of
// `bad` as the learner words it.
std::pair<std::vector<std::vector<float>>, std::string> TrainedAtDefaultAndAt(const std::string& key,
                                                                              const std::string& value,
                                                                              const std::string& bad) {
  const learners::TrainSet s = TinySet();
  std::vector<std::vector<float>> weights;
  for (const std::string& v : {std::string("0"), value}) {
    auto l = Small(3);
    l->config().Set(key, v);
    const std::string canonical = l->config().Canonical(ConfigSchema::Part::kTraining);
    EXPECT_EQ(canonical.find(key + "=") != std::string::npos, v != "0") << canonical;
    const std::string dir = Temp(key + "_" + v);
    l->Train(s, {dir, 0, {}});
    l->Save(dir + "/policy.safetensors");
    weights.push_back(
        LoadSafetensors(dir + "/policy.safetensors").tensors.at("model.model.final_conv.1.weight").ToVector());
  }
  auto l = Small();
  l->config().Set(key, bad);
  return {weights, testing::ErrorOf([&] { l->Train(s, {Temp(key + "_refused"), 0, {}}); })};
}

// Shifting the training frames' feature maps changes what is learned; at its default of 0 the
// key is not part of a run's identity, so runs stored before it existed keep their hashes.
TEST(DiffusionPolicy, FeatureShiftAugmentsTrainingAndIsNoPartOfAnUnshiftedRunsIdentity) {
  const auto [weights, refused] = TrainedAtDefaultAndAt("feature_shift", "2", "16");
  EXPECT_NE(weights[0], weights[1]) << "the shifted maps are what the camera projection learned from";
  EXPECT_EQ(refused, "diffusion key 'feature_shift' must be in [0, 16), got 16");
}

// Min-SNR-γ: each timestep's weight against the closed form of the cosine schedule's ᾱ, the
// weighted loss against the explicit weighted mean, and the key out of a default run's identity.
TEST(DiffusionPolicy, MinSnrWeightsTheNoiseLossByTheClosedFormAndIsNoPartOfTheDefaultIdentity) {
  const NoiseSchedule schedule(100);
  const auto cosine = [](double x) {
    return std::pow(std::cos((x + 0.008) / 1.008 * std::numbers::pi / 2), 2);
  };
  const std::vector<int64_t> t = {0, 10, 40, 70, 98};
  const Tensor w = MinSnrWeights(schedule, t, 5.0);
  ASSERT_EQ(w.shape(), (Shape{5, 1, 1}));
  for (size_t b = 0; b < t.size(); ++b) {
    const double a = cosine((t[b] + 1) / 100.0) / cosine(0), snr = a / (1 - a);
    EXPECT_NEAR(w.data()[b], std::min(snr, 5.0) / snr, 1e-6) << t[b];
  }
  EXPECT_LT(w.data()[0], 0.01) << "the least noisy step (SNR ≈ 1e4) weighs little";
  EXPECT_EQ(w.data()[4], 1.0f) << "a step noisier than SNR γ keeps its whole weight";

  Rng rng(3);
  Tensor predicted = Tensor::Empty({5, 2, 3}), noise = Tensor::Empty({5, 2, 3});
  rng.FillNormal(predicted, 0, 1);
  rng.FillNormal(noise, 0, 1);
  double expected = 0;
  for (int64_t b = 0; b < 5; ++b)
    for (int64_t i = 0; i < 6; ++i) {
      const double e = predicted.data()[b * 6 + i] - noise.data()[b * 6 + i];
      expected += w.data()[b] * e * e / 30;
    }
  EXPECT_NEAR(NoiseLoss(Var(predicted), noise, w).value().data()[0], expected, 1e-6);

  const auto [weights, refused] = TrainedAtDefaultAndAt("min_snr_gamma", "5", "-1");
  EXPECT_NE(weights[0], weights[1]) << "the weighting is what the UNet learned from";
  EXPECT_EQ(refused, "diffusion key 'min_snr_gamma' must be a finite number ≥ 0 (0: off), got -1");
}

TEST(DiffusionPolicy, RefusesWhatTheUnetCannotRunByKey) {
  const learners::TrainSet s = TinySet();
  const auto refused = [&](const std::string& key, const std::string& value) {
    auto l = Small();
    l->config().Set(key, value);
    return testing::ErrorOf([&] { l->Train(s, {Temp("refused"), 0, {}}); });
  };
  EXPECT_EQ(refused("horizon", "15"), "diffusion key 'horizon' (15) must be a multiple of 2 for 2 UNet levels");
  EXPECT_EQ(refused("down_dims", "16,20"),
            "diffusion key 'down_dims': every width must be a positive multiple of 'groups' (8), got 20");
  EXPECT_EQ(refused("n_action_steps", "16"),
            "diffusion key 'n_action_steps' must be in [1, horizon - n_obs_steps + 1 = 15], got 16");
  EXPECT_NE(refused("sampler", "ddpn").find("did you mean 'ddpm'"), std::string::npos);
  EXPECT_EQ(refused("kernel", "4"), "diffusion key 'kernel' must be odd (same-length convolutions), got 4");
}

}  // namespace
}  // namespace g2p::diffusion
