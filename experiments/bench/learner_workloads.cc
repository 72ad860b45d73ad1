// The learner benchmark (see learner_workloads.h).
#include "experiments/bench/learner_workloads.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/optim/optimizer.h"
#include "core/parallel/parallel.h"
#include "experiments/bench/measure.h"
#include "experiments/policy/frame_adapter.h"
#include "learners/act/act.h"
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

double TrainSps(bool affordance, double seconds) {
  act::ActShape s;  // the defaults of ActConfig: d 128, 8 heads, ff 512, 4 + 1 layers, CVAE 2, chunk 20
  s.affordance = affordance;
  Rng init(0, 1);
  act::ActModel model(s, init);
  AdamW opt({{"all", model.Parameters(), 1e-4, 1e-4}});
  const act::ActBatch b = RandomBatch(s, affordance);
  Tensor noise = Tensor::Zeros({kBatch, s.latent});
  Rng dropout(1);
  return ItemsPerSecond(
      [&] {
        const act::ActLoss l = act::ActLossOf(model(b, noise, dropout), b, 10.0);
        opt.ZeroGrad();
        l.total.Backward();
        ClipGradNorm(model.Parameters(), 10.0);
        opt.Step();
      },
      kBatch, {2, 3, seconds});
}

// An ACT policy with injection, trained for one step on one scripted demo: its speed, not its skill.
std::unique_ptr<act::ActLearner> UntrainedPolicy(const tasks::TaskSpec& task) {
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
  // A run directory of its own, removed after: one left by another build's bench would be a
  // different run, which training refuses to resume.
  const auto dir = std::filesystem::temp_directory_path() / ("g2p_bench_act_" + std::to_string(::getpid()));
  l->Train(set, {dir.string(), 0, {}});
  std::filesystem::remove_all(dir);
  return l;
}

}  // namespace

LearnerResults RunLearnerWorkloads(double seconds) {
  LearnerResults r;
  r.threads = MaxThreads();
  r.act_train_sps = TrainSps(true, seconds);
  r.act_target_only_train_sps = TrainSps(false, seconds);
  const tasks::TaskSpec& task = tasks::FindTask("bottle_on_cabinet");
  const auto learner = UntrainedPolicy(task);
  tasks::TaskInstance env(task, 9);
  const learners::Frame frame = experiments::ToFrame(env.Observe(true), task.prompt());
  r.act_infer_ms = 1000.0 / ItemsPerSecond([&] { learner->PredictChunk(frame); }, 1, {2, 5, seconds});
  const ThreadLimit one_core(1);
  int64_t steps = 0;
  double wall = 0;
  for (uint64_t seed = 0; wall < seconds || seed < 1; ++seed) {
    tasks::TaskInstance e(task, 100 + seed);
    experiments::LearnedTaskPolicy policy(learner->NewPolicy(seed), task.prompt());
    tasks::RolloutOptions o;
    o.horizon = 100;
    const auto t0 = std::chrono::steady_clock::now();
    steps += tasks::Rollout(e, policy, o).steps;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  r.rollout_steps_per_s = steps / wall;
  return r;
}

std::string ToJson(const LearnerResults& r) {
  return nlohmann::json({{"act_train_sps", r.act_train_sps},
                         {"act_target_only_train_sps", r.act_target_only_train_sps},
                         {"act_infer_ms", r.act_infer_ms},
                         {"rollout_steps_per_s", r.rollout_steps_per_s},
                         {"threads", r.threads}})
      .dump();
}

std::string ToTable(const LearnerResults& r) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << "g2p bench learners (" << r.threads << " threads; the rollout on 1)\n"
     << "  act_train_sps              " << r.act_train_sps << "  samples/s (batch 32, with affordance injection)\n"
     << "  act_target_only_train_sps  " << r.act_target_only_train_sps << "  samples/s (batch 32)\n"
     << "  act_infer_ms               " << r.act_infer_ms << "  ms per policy step (backbone + ACT + heads)\n"
     << "  rollout_steps_per_s        " << r.rollout_steps_per_s << "  control steps/s, learned ACT, 1 thread\n";
  return os.str();
}

}  // namespace g2p::bench
