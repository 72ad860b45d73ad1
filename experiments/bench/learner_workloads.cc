// The learner benchmark (see learner_workloads.h).
#include "experiments/bench/learner_workloads.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "core/optim/optimizer.h"
#include "core/parallel/parallel.h"
#include "core/util/registry.h"
#include "experiments/bench/measure.h"
#include "experiments/policy/frame_adapter.h"
#include "learners/act/act.h"
#include "learners/diffusion/diffusion_model.h"
#include "learners/diffusion/noise_schedule.h"
#include "learners/smolvla/vla_model.h"
#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/rollout.h"

namespace g2p::bench {
namespace {

constexpr int64_t kBatch = 32;

act::ActBatch RandomBatch(const act::ActShape& s, bool affordance) {
  Rng rng(7);
  act::ActBatch b;
  b.tokens = Tensor::Empty({kBatch, s.image_tokens, s.channels});
  b.proprio = Tensor::Empty({kBatch, learners::kProprioDim});
  b.actions = Tensor::Empty({kBatch, s.chunk, kActionDim});
  b.action_pad = Tensor::Zeros({kBatch, s.chunk});
  for (Tensor* t : {&b.tokens, &b.proprio, &b.actions}) rng.FillNormal(*t, 0.0, 1.0);
  if (affordance || s.keypoints > 0)
    for (Tensor* t : {&b.policy_features, &b.wrist_features}) {
      *t = Tensor::Empty({kBatch, s.channels, kFeatureGrid, kFeatureGrid});
      rng.FillUniform(*t, 0.0, 1.0);
    }
  return b;
}

StepRate ActTrain(bool affordance, double seconds) {
  act::ActShape s;  // the defaults of ActConfig: d 128, 8 heads, ff 512, 4 + 1 layers, CVAE 2, chunk 20
  s.affordance = affordance;
  Rng init(0, 1);
  act::ActModel model(s, init);
  AdamW opt({{"all", model.Parameters(), 1e-4, 1e-4}});
  const act::ActBatch b = RandomBatch(s, affordance);
  Tensor noise = Tensor::Zeros({kBatch, s.latent});
  Rng dropout(1);
  return MeasureStep(
      [&] {
        const act::ActLoss l = act::ActLossOf(model(b, noise, dropout), b, 10.0);
        opt.ZeroGrad();
        l.total.Backward();
        ClipGradNorm(model.Parameters(), 10.0);
        opt.Step();
      },
      kBatch, {2, 3, seconds});
}

// Diffusion Policy at its defaults (DiffusionConfig: UNet 64/128/256, 2 observation steps, 16
// keypoints a camera, horizon 16), Target-Only, batch 64: one optimiser step of ε-prediction
// with the EMA update, features given (as training reads them from the encoded demos).
constexpr int64_t kDiffusionBatch = 64;

diffusion::DiffusionBatch RandomDiffusionBatch(const diffusion::DiffusionShape& s, int64_t n, Rng& rng) {
  diffusion::DiffusionBatch b;
  for (Tensor* t : {&b.policy_features, &b.wrist_features}) {
    *t = Tensor::Empty({n * s.n_obs_steps, s.channels, kFeatureGrid, kFeatureGrid});
    rng.FillUniform(*t, 0.0, 1.0);
  }
  b.proprio = Tensor::Empty({n, s.n_obs_steps * learners::kProprioDim});
  rng.FillNormal(b.proprio, 0.0, 1.0);
  return b;
}

StepRate DiffusionTrain(double seconds) {
  const diffusion::DiffusionShape s;
  Rng init(0, 1), rng(7);
  diffusion::DiffusionModel model(s, init), averaged(s, init);
  const std::vector<Var> params = model.Parameters();
  std::vector<Tensor> into;
  for (const Var& p : averaged.Parameters()) into.push_back(p.value());
  AdamW opt({{"all", params, 1e-4, 1e-6}}, {.beta1 = 0.95, .beta2 = 0.999});
  Ema ema(params, into, {.power = 0.75});
  const diffusion::NoiseSchedule schedule(100);
  const diffusion::DiffusionBatch b = RandomDiffusionBatch(s, kDiffusionBatch, rng);
  Tensor actions = Tensor::Empty({kDiffusionBatch, 16, kActionDim}), noise = actions.Clone();  // horizon 16
  rng.FillUniform(actions, -1.0, 1.0);
  rng.FillNormal(noise, 0.0, 1.0);
  std::vector<int64_t> t(kDiffusionBatch);
  for (auto& k : t) k = rng.Integer(0, 100);
  const Tensor noisy = schedule.AddNoise(actions, noise, t);
  int64_t step = 0;
  return MeasureStep(
      [&] {
        const Var mse = Mean(Pow(model.PredictNoise(Var(noisy), t, model.Conditioning(b)) - Constant(noise), 2.0));
        opt.ZeroGrad();
        mse.Backward();
        opt.Step();
        ema.UpdateAt(params, step++);
      },
      kDiffusionBatch, {2, 3, seconds});
}

// One action sequence at inference on one core: the conditioning from given features, then the
// default 8 DDIM steps of the UNet at batch 1.
double DiffusionInferMs(double seconds) {
  const ThreadLimit one_core(1);
  const diffusion::DiffusionShape s;
  Rng init(0, 1), rng(8);
  diffusion::DiffusionModel model(s, init);
  model.Train(false);
  const diffusion::NoiseSchedule schedule(100);
  const diffusion::DiffusionBatch b = RandomDiffusionBatch(s, 1, rng);
  return 1000.0 / ItemsPerSecond(
                      [&] {
                        NoGradGuard no_grad;
                        diffusion::SampleSequence(model, schedule, model.Conditioning(b), {}, rng);
                      },
                      1, {2, 5, seconds});
}

// The SmolVLA-like model at SmolVlaConfig's defaults (width 128, 4 + 4 layers, expert 0.75×,
// chunk 50, 16 keypoints a camera, a 6-word instruction), Target-Only, features given.
smolvla::VlaBatch RandomVlaBatch(const smolvla::VlaShape& s, int64_t n, Rng& rng) {
  smolvla::VlaBatch b;
  b.tokens = Tensor::Empty({n, s.image_tokens, s.channels});
  b.state = Tensor::Zeros({n, s.state_dim});
  rng.FillNormal(b.tokens, 0.0, 1.0);
  for (int64_t i = 0; i < n * learners::kProprioDim; ++i)
    b.state.data()[(i / learners::kProprioDim) * s.state_dim + i % learners::kProprioDim] =
        static_cast<float>(rng.Normal());
  for (Tensor* t : {&b.policy_features, &b.wrist_features}) {
    *t = Tensor::Empty({n, s.channels, kFeatureGrid, kFeatureGrid});
    rng.FillUniform(*t, 0.0, 1.0);
  }
  b.words.assign(n, {2, 3, 4, 5, 3, 6});
  return b;
}

smolvla::VlaShape VlaDefaults() {
  smolvla::VlaShape s;
  s.vocabulary = 8;
  return s;
}

// One AdamW step of flow matching at batch 32: prefix, velocity, loss, backward.
StepRate SmolVlaTrain(double seconds) {
  const smolvla::VlaShape s = VlaDefaults();
  Rng init(0, 1), rng(7);
  smolvla::VlaModel model(s, init);
  AdamW opt({{"all", model.Parameters(), 1e-4, 1e-10}}, {.beta1 = 0.9, .beta2 = 0.95});
  const smolvla::VlaBatch b = RandomVlaBatch(s, kBatch, rng);
  Tensor x_t = Tensor::Empty({kBatch, s.chunk, s.action_dim}), target = x_t.Clone(),
         pad = Tensor::Zeros({kBatch, s.chunk});
  rng.FillNormal(x_t, 0.0, 1.0);
  rng.FillNormal(target, 0.0, 1.0);
  std::vector<double> t(kBatch);
  for (double& v : t) v = smolvla::FlowTime(rng.Uniform());
  return MeasureStep(
      [&] {
        const Var loss =
            smolvla::FlowMatchingLoss(model.Velocity(model.Prefix(b), Constant(x_t), t), target, pad, kActionDim);
        opt.ZeroGrad();
        loss.Backward();
        ClipGradNorm(model.Parameters(), 10.0);
        opt.Step();
      },
      kBatch, {2, 3, seconds});
}

// One chunk at inference on one core: the prefix once (or, cache = false, at every step), then
// 10 Euler steps of the expert at batch 1.
double SmolVlaInferMs(double seconds, bool cache) {
  const ThreadLimit one_core(1);
  const smolvla::VlaShape s = VlaDefaults();
  Rng init(0, 1), rng(8);
  smolvla::VlaModel model(s, init);
  model.Train(false);
  const smolvla::VlaBatch b = RandomVlaBatch(s, 1, rng);
  Tensor noise = Tensor::Empty({1, s.chunk, s.action_dim});
  rng.FillNormal(noise, 0.0, 1.0);
  return 1000.0 / ItemsPerSecond([&] { model.Sample(b, noise, 10, cache); }, 1, {2, 5, seconds});
}

// An ACT policy with injection, trained for one step on one scripted demo: its speed, not its skill.
std::unique_ptr<act::ActLearner> UntrainedPolicy(const tasks::TaskSpec& task, const std::string& backbone) {
  tasks::TaskInstance env(task, 3);
  tasks::ScriptedDemonstrator scripted(env, 3);
  learners::TrainSet set;
  set.task = task.name();
  set.instruction = task.prompt();
  set.demos.emplace_back();
  tasks::RolloutOptions o;
  o.record = true;
  tasks::Rollout(env, scripted, o, &set.demos[0]);
  auto l = std::make_unique<act::ActLearner>();
  l->config().Set("steps", "1");
  l->config().Set("method", "scratch");
  l->config().Set("backbone", backbone);
  // A run directory of its own, removed after: one left by another build's bench would be a
  // different run, which training refuses to resume.
  const auto dir = std::filesystem::temp_directory_path() / ("g2p_bench_act_" + std::to_string(::getpid()));
  l->Train(set, {dir.string(), 0, {}});
  std::filesystem::remove_all(dir);
  return l;
}

// Control steps per second of the policy acting in the task on one thread.
double RolloutStepsPerSecond(const tasks::TaskSpec& task, const act::ActLearner& learner, double seconds) {
  const ThreadLimit one_core(1);
  int64_t steps = 0;
  double wall = 0;
  for (uint64_t seed = 0; wall < seconds || seed < 1; ++seed) {
    tasks::TaskInstance e(task, 100 + seed);
    experiments::LearnedTaskPolicy policy(learner.NewPolicy(seed), task.prompt());
    tasks::RolloutOptions o;
    o.horizon = 100;
    const auto t0 = std::chrono::steady_clock::now();
    steps += tasks::Rollout(e, policy, o).steps;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return steps / wall;
}

}  // namespace

LearnerResults RunLearnerWorkloads(double seconds, const std::string& only) {
  const std::vector<std::string> keys = {
      "act_train_sps",       "act_target_only_train_sps",  "act_infer_ms",     "diffusion_train_sps",
      "diffusion_infer_ms",  "smolvla_train_sps",          "smolvla_infer_ms", "smolvla_infer_nocache_ms",
      "rollout_steps_per_s", "rollout_learned_steps_per_s"};
  const auto want = [&](const std::string& key) {
    return only.empty() || key.rfind(only, 0) == 0;
  };
  if (std::none_of(keys.begin(), keys.end(), want)) FailUnknownName("learners workload", only, keys);
  LearnerResults r;
  r.threads = MaxThreads();
  const auto train = [](StepRate rate, double& sps, double& gflops) {
    sps = rate.items_per_second;
    gflops = rate.gflops;
  };
  if (want("act_train_sps")) train(ActTrain(true, seconds), r.act_train_sps, r.act_train_gflops);
  if (want("act_target_only_train_sps"))
    train(ActTrain(false, seconds), r.act_target_only_train_sps, r.act_target_only_train_gflops);
  if (want("diffusion_train_sps")) train(DiffusionTrain(seconds), r.diffusion_train_sps, r.diffusion_train_gflops);
  if (want("diffusion_infer_ms")) r.diffusion_infer_ms = DiffusionInferMs(seconds);
  if (want("smolvla_train_sps")) train(SmolVlaTrain(seconds), r.smolvla_train_sps, r.smolvla_train_gflops);
  if (r.act_train_sps + r.act_target_only_train_sps + r.diffusion_train_sps + r.smolvla_train_sps > 0)
    r.gemm_gflops = GemmGflops({2, 3, std::min(seconds, 2.0)});
  if (want("smolvla_infer_ms")) r.smolvla_infer_ms = SmolVlaInferMs(seconds, true);
  if (want("smolvla_infer_nocache_ms")) r.smolvla_infer_nocache_ms = SmolVlaInferMs(seconds, false);
  if (!want("act_infer_ms") && !want("rollout_steps_per_s") && !want("rollout_learned_steps_per_s")) return r;
  const tasks::TaskSpec& task = tasks::FindTask("bottle_on_cabinet");
  if (want("act_infer_ms") || want("rollout_steps_per_s")) {
    const auto learner = UntrainedPolicy(task, "embedded");
    tasks::TaskInstance env(task, 9);
    const learners::Frame frame = experiments::ToFrame(env.Observe(true), task.prompt());
    if (want("act_infer_ms"))
      r.act_infer_ms = 1000.0 / ItemsPerSecond([&] { learner->PredictChunk(frame); }, 1, {2, 5, seconds});
    if (want("rollout_steps_per_s")) r.rollout_steps_per_s = RolloutStepsPerSecond(task, *learner, seconds);
  }
  if (want("rollout_learned_steps_per_s"))
    r.rollout_learned_steps_per_s = RolloutStepsPerSecond(task, *UntrainedPolicy(task, "learned"), seconds);
  return r;
}

namespace {
// The measured workloads (a skipped one stays 0), with their units for the table.
std::vector<std::tuple<std::string, double, std::string>> Measured(const LearnerResults& r) {
  std::vector<std::tuple<std::string, double, std::string>> rows = {
      {"act_train_sps", r.act_train_sps, "samples/s (batch 32, with affordance injection)"},
      {"act_target_only_train_sps", r.act_target_only_train_sps, "samples/s (batch 32)"},
      {"act_infer_ms", r.act_infer_ms, "ms per policy step (backbone + ACT + heads)"},
      {"diffusion_train_sps", r.diffusion_train_sps, "samples/s (batch 64, Target-Only, with the EMA)"},
      {"diffusion_infer_ms", r.diffusion_infer_ms, "ms per action sequence (8 DDIM steps, 1 thread)"},
      {"smolvla_train_sps", r.smolvla_train_sps, "samples/s (batch 32, Target-Only, chunk 50)"},
      {"smolvla_infer_ms", r.smolvla_infer_ms, "ms per chunk (prefix cached, 10 Euler steps, 1 thread)"},
      {"smolvla_infer_nocache_ms", r.smolvla_infer_nocache_ms, "ms per chunk recomputing the prefix every step"},
      {"rollout_steps_per_s", r.rollout_steps_per_s, "control steps/s, learned ACT, 1 thread"},
      {"rollout_learned_steps_per_s", r.rollout_learned_steps_per_s, "the same observing through the learned backbone"},
      {"gemm_gflops", r.gemm_gflops, "GFLOP/s of a 1024³ GEMM, this process and threads"}};
  for (const auto& [key, gflops] : {std::pair<std::string, double>{"act_train", r.act_train_gflops},
                                    {"act_target_only_train", r.act_target_only_train_gflops},
                                    {"diffusion_train", r.diffusion_train_gflops},
                                    {"smolvla_train", r.smolvla_train_gflops}}) {
    if (gflops == 0) continue;
    rows.emplace_back(key + "_gflops", gflops, "GFLOP/s of the step's GEMMs");
    rows.emplace_back(key + "_of_gemm", gflops / r.gemm_gflops, "of gemm_gflops");
  }
  std::erase_if(rows, [](const auto& row) { return std::get<1>(row) == 0; });
  return rows;
}
}  // namespace

std::string ToJson(const LearnerResults& r) {
  nlohmann::json j = {{"threads", r.threads}};
  for (const auto& [key, value, unit] : Measured(r)) j[key] = value;
  return j.dump();
}

std::string ToTable(const LearnerResults& r) {
  std::ostringstream os;
  os << std::fixed << "g2p bench learners (" << r.threads << " threads; inference and the rollout on 1)\n";
  for (const auto& [key, value, unit] : Measured(r)) {
    os.precision(key.ends_with("_of_gemm") ? 2 : 1);  // a fraction
    os << "  " << key << std::string(std::max<size_t>(1, 30 - key.size()), ' ') << value << "  " << unit << "\n";
  }
  return os.str();
}

}  // namespace g2p::bench
