// The pre-training loop.
#include "learners/affordance/pretrain.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "core/io/safetensors.h"
#include "core/io/step_log.h"
#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "core/util/registry.h"

namespace g2p::affordance {
namespace {

constexpr const char* kLearnerName = "affordance";

nlohmann::json MetricsJson(const AffordanceMetrics& m) {
  return {{"pck2", m.pck2},
          {"pck4", m.pck4},
          {"pck8", m.pck8},
          {"position_error_m", m.position_error_m},
          {"rotation_error_deg", m.rotation_error_deg},
          {"contacts", m.contacts}};
}

// The shortest text that reads back as the same double: a resumed run compares its validations
// against exactly the best it had (std::to_string keeps 6 decimals).
std::string Exact(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// The run's state between steps.
struct Run {
  Rng init;  // declared first: the heads draw their initial weights from it
  AffordanceHeads heads;
  AdamW opt;
  CheckpointInfo info;  // learner, config, step; extra: best_val_pck8, best_val_position_m, best_step
  double best = -1;     // PCK@8 of the best checkpoint
  double best_position = std::numeric_limits<double>::infinity();  // its sub-goal position error
  // subgoal_fit = from_mean: the sub-goal head's own best validation position error, and the
  // parameters of each head at its best step (the kept checkpoint joins them).
  double best_subgoal = std::numeric_limits<double>::infinity();
  std::map<std::string, Tensor> kept_contact, kept_subgoal;

  // Better by contact PCK@8, ties (PCK 0 early in training, say) broken by the sub-goal error
  // (joint: the two heads are kept together) or by PCK@4, then PCK@2 (from_mean: the sub-goal
  // head is kept apart), so the first validation is not the best merely for being first.
  bool Improves(const AffordanceMetrics& m, const std::string& subgoal_fit) const {
    if (m.pck8 != best) return m.pck8 > best;
    if (subgoal_fit == "joint") return m.position_error_m < best_position;
    return std::pair(m.pck4, m.pck2) > std::pair(best_pck4, best_pck2);
  }
  double best_pck4 = -1, best_pck2 = -1;  // of the kept contact head (from_mean's tie-breaks)

  Run(int64_t channels, const PretrainOptions& o, std::string config)
      : init(o.seed, 1), heads(channels, init), opt({{"heads", heads.Parameters(), o.lr, o.weight_decay}}) {
    info.learner = kLearnerName;
    info.config = std::move(config);
  }
};

// A copy of the parameters whose names begin with `prefix` ("contact." or "subgoal.").
std::map<std::string, Tensor> HeadState(const AffordanceHeads& heads, const std::string& prefix) {
  std::map<std::string, Tensor> out;
  for (const auto& [name, t] : heads.State())
    if (name.rfind(prefix, 0) == 0) out[name] = t.Clone();
  return out;
}

// The kept checkpoint's heads: every head at its own best step.
void JoinKept(const Run& run, AffordanceHeads& into) {
  std::map<std::string, Tensor> state = into.State();
  for (const auto* kept : {&run.kept_contact, &run.kept_subgoal})
    for (const auto& [name, t] : *kept) state[name] = t;
  into.LoadState(state, "the kept heads");
}

// subgoal_fit = from_mean: the sub-goal head's last layer maps every frame to the mean sub-goal
// of the training rows, so training starts from the constant predictor it must beat.
void StartSubgoalAtTheMean(const CachedSet& data, const std::vector<int64_t>& train, AffordanceHeads& heads) {
  int64_t valid = 0;
  const std::array<double, 9> mean = MeanSubgoal(data.targets, train, &valid);
  if (valid == 0) return;  // no sub-goal to learn (a task replica's cache): the head stays as drawn
  std::map<std::string, Tensor> state = heads.State();
  Tensor& w = state.at("subgoal.fc3.weight");
  Tensor& b = state.at("subgoal.fc3.bias");
  w = Tensor::Zeros(w.shape());
  b = Tensor::Empty(b.shape());
  for (int j = 0; j < 9; ++j) b.data()[j] = static_cast<float>(mean[j]);
  heads.LoadState(state, "the training rows' mean sub-goal");
}

// Resumes from `last` if it holds this run; refuses a checkpoint of another run.
bool Resume(const std::string& last, const PretrainOptions& o, int64_t channels, Run& run, PretrainResult& result) {
  const auto stored = ResumeSameRun(last, run.heads, &run.opt, run.info);
  if (!stored) return false;
  run.info = *stored;
  run.best = std::stod(run.info.extra.at("best_val_pck8"));
  if (run.info.extra.count("best_val_position_m"))
    run.best_position = std::stod(run.info.extra.at("best_val_position_m"));
  if (run.info.extra.count("best_val_subgoal_position_m"))
    run.best_subgoal = std::stod(run.info.extra.at("best_val_subgoal_position_m"));
  if (run.info.extra.count("best_pck4")) run.best_pck4 = std::stod(run.info.extra.at("best_pck4"));
  if (run.info.extra.count("best_pck2")) run.best_pck2 = std::stod(run.info.extra.at("best_pck2"));
  result.best_step = std::stoll(run.info.extra.at("best_step"));
  result.resumed = true;
  if (std::filesystem::exists(o.out)) {  // each head's best, as the kept checkpoint joined them
    Rng unused(0);
    AffordanceHeads kept(channels, unused);
    LoadModule(kept, o.out);
    run.kept_contact = HeadState(kept, "contact.");
    run.kept_subgoal = HeadState(kept, "subgoal.");
  }
  return true;
}

// The batch depends on (seed, step) only, so the next one can be read while this one trains.
std::vector<int64_t> BatchRows(const std::vector<int64_t>& train, const PretrainOptions& o, int64_t step) {
  Rng rng(o.seed, 1000 + static_cast<uint64_t>(step));
  std::vector<int64_t> rows(o.batch);
  for (auto& r : rows) r = train[static_cast<size_t>(rng.Integer(0, static_cast<int64_t>(train.size())))];
  return rows;
}

// Reads a step's features on a thread of its own (the rows come from disk: FeatureRows).
std::future<Tensor> Prefetch(const CachedSet& data, const std::vector<int64_t>& train, const PretrainOptions& o,
                             int64_t step) {
  return std::async(std::launch::async,
                    [&data, &train, &o, step] { return data.features.Gather(BatchRows(train, o, step)); });
}

LossTerms TrainStep(const CachedSet& data, const std::vector<int64_t>& train, const PretrainOptions& o,
                    const Schedule& schedule, int64_t step, const Tensor& features, Run& run) {
  const LossTerms loss =
      AffordanceLoss(run.heads(Var(features)), GatherTargets(data.targets, BatchRows(train, o, step), o.sigma_cells));
  run.opt.ZeroGrad();
  loss.total.Backward();
  CheckFiniteStep(
      "pre-training", step,
      {{"heatmap", loss.heatmap}, {"coord", loss.coord}, {"position", loss.position}, {"rotation", loss.rotation}},
      ClipGradNorm(run.heads.Parameters(), 1.0), "non-finite features or targets?");
  run.opt.SetLrFactor(schedule.Factor(step));
  run.opt.Step();
  return loss;
}

// Validation, the kept checkpoint (o.out) when a head improves, and the resumable one (OUT.last).
// `initial`: before the first step, where only the sub-goal head (at the training mean) is a
// candidate and nothing is checkpointed for resuming.
void Validate(const CachedSet& data, const std::vector<int64_t>& val, const PretrainOptions& o, Run& run,
              PretrainResult& result, PretrainProgress& p, nlohmann::json& line, bool initial = false) {
  const AffordanceMetrics m = Evaluate(run.heads, data.features, data.targets, val);
  p.val_pck8 = m.pck8;
  line["val"] = MetricsJson(m);
  run.info.step = p.step;
  bool kept = false;
  if (!initial && run.Improves(m, o.subgoal_fit)) {
    run.best = m.pck8;
    run.best_pck4 = m.pck4, run.best_pck2 = m.pck2;
    run.best_position = m.position_error_m;
    result.best_step = p.step;
    run.kept_contact = HeadState(run.heads, "contact.");
    if (o.subgoal_fit == "joint") run.kept_subgoal = HeadState(run.heads, "subgoal.");
    kept = true;
  }
  if (o.subgoal_fit == "from_mean" && m.subgoals > 0 && m.position_error_m < run.best_subgoal) {
    run.best_subgoal = m.position_error_m;
    run.kept_subgoal = HeadState(run.heads, "subgoal.");
    line["kept_subgoal"] = true;
    kept = true;
  }
  if (kept && !run.kept_contact.empty()) {
    Rng unused(0);
    AffordanceHeads joined(data.features.channels(), unused);
    JoinKept(run, joined);
    // joint keeps both heads from this step, whose metrics are m; from_mean's may come from two.
    result.best = o.subgoal_fit == "joint" ? m : Evaluate(joined, data.features, data.targets, val);
    CheckpointInfo best = run.info;
    best.extra = {{"val_pck8", std::to_string(result.best.pck8)},
                  {"channels", std::to_string(data.features.channels())}};
    SaveCheckpoint(o.out, joined, nullptr, best);
  }
  run.info.extra = {{"best_val_pck8", Exact(run.best)},
                    {"best_val_position_m", Exact(run.best_position)},
                    {"best_val_subgoal_position_m", Exact(run.best_subgoal)},
                    {"best_pck4", Exact(run.best_pck4)},
                    {"best_pck2", Exact(run.best_pck2)},
                    {"best_step", std::to_string(result.best_step)}};
}

void Record(PretrainProgress& p, const LossTerms& loss) {
  p.loss = loss.total.value().data()[0];
  p.heatmap = loss.heatmap.value().data()[0];
  p.coord = loss.coord.value().data()[0];
  p.position = loss.position.value().data()[0];
  p.rotation = loss.rotation.value().data()[0];
}

}  // namespace

ConfigSchema PretrainSchema(PretrainOptions& o) {
  ConfigSchema s("pretrain");
  s.Add("steps", &o.steps, "optimiser steps");
  s.Add("batch", &o.batch, "samples per step");
  s.Add("lr", &o.lr, "peak learning rate (AdamW)");
  s.Add("weight_decay", &o.weight_decay, "AdamW's decoupled weight decay");
  s.Add("warmup", &o.warmup, "linear warm-up steps before the cosine decay");
  s.Add("sigma_cells", &o.sigma_cells, "σ of the Gaussian heatmap target, in cells of 64");
  s.Add("val_fraction", &o.val_fraction, "fraction of episodes held out for validation");
  s.Add("eval_every", &o.eval_every, "steps between validations (and checkpoints)");
  s.Add("seed", &o.seed, "initialisation and batch draws");
  s.Add("subgoal_fit", &o.subgoal_fit,
        "from_mean (the sub-goal head starts as the training rows' mean sub-goal and is kept at its own best "
        "validation step) or joint (random initialisation, kept with the contact head's best step)");
  s.MarkAtLeast({"lr", "weight_decay", "warmup"}, 0);
  s.MarkAtLeast({"steps", "batch", "eval_every"}, 1);
  return s;
}

std::string PretrainConfig(const CachedSet& data, const PretrainOptions& o) {
  PretrainOptions copy = o;
  const uint64_t h = HashBytes(data.targets.data(), static_cast<size_t>(data.targets.numel()) * sizeof(float),
                               data.features.content_hash());
  return PretrainSchema(copy).Canonical() + "data_content_hash=" + Hex64(h) +
         "\nchannels=" + std::to_string(data.features.channels()) + "\n";
}

void SplitByEpisode(const CachedSet& data, double val_fraction, std::vector<int64_t>* train,
                    std::vector<int64_t>* val) {
  std::vector<bool> held(data.episodes.size());
  bool any = false;
  for (size_t e = 0; e < held.size(); ++e) any |= held[e] = IsValidationEpisode(data.episodes[e], val_fraction);
  // Too few episodes for the hash to split: hold out the last one, train on the rest.
  const bool all = std::find(held.begin(), held.end(), false) == held.end();
  if (held.size() > 1 && (!any || all)) {
    std::fill(held.begin(), held.end(), false);
    held.back() = true;
  }
  for (int64_t i = 0; i < data.targets.size(0); ++i)
    (held[static_cast<size_t>(data.targets.data()[i * kTargetColumns + kEpisode])] ? val : train)->push_back(i);
}

PretrainResult Pretrain(const CachedSet& data, const PretrainOptions& o,
                        const std::function<void(const PretrainProgress&)>& progress) {
  PretrainResult result;
  std::vector<int64_t> train, val;
  SplitByEpisode(data, o.val_fraction, &train, &val);
  if (train.empty() || val.empty())
    G2P_FAIL("pre-training needs at least two episodes (one held out for validation); the cache has ",
             data.episodes.size());
  result.train_rows = static_cast<int64_t>(train.size());
  result.val_rows = static_cast<int64_t>(val.size());
  // Batches draw rows with replacement, so a batch beyond the training rows repeats them and one
  // far beyond fails only at allocation: refuse it before anything is written.
  if (o.batch > result.train_rows)
    G2P_FAIL("--batch ", o.batch, " exceeds the cache's ", result.train_rows, " training rows");
  if (o.subgoal_fit != "from_mean" && o.subgoal_fit != "joint")
    G2P_FAIL("pretrain key 'subgoal_fit' must be from_mean or joint, got '", o.subgoal_fit, "'");
  Run run(data.features.channels(), o, PretrainConfig(data, o));
  const int64_t start =
      Resume(o.out + ".last.safetensors", o, data.features.channels(), run, result) ? run.info.step : 0;
  const Schedule schedule{Schedule::Kind::kWarmupCosine, o.warmup, o.steps};
  std::ofstream log = OpenStepLog(o.out + ".jsonl", start);
  const auto t0 = std::chrono::steady_clock::now();
  PretrainProgress p;
  p.steps = o.steps;
  if (start == 0 && o.subgoal_fit == "from_mean") {
    StartSubgoalAtTheMean(data, train, run.heads);
    // The mean itself is the first sub-goal kept (the log's lines are the training steps').
    nlohmann::json unlogged;
    Validate(data, val, o, run, result, p, unlogged, /*initial=*/true);
  }
  std::future<Tensor> next = start < o.steps ? Prefetch(data, train, o, start) : std::future<Tensor>();
  for (int64_t step = start; step < o.steps; ++step) {
    const Tensor features = next.get();
    if (step + 1 < o.steps) next = Prefetch(data, train, o, step + 1);
    Record(p, TrainStep(data, train, o, schedule, step, features, run));
    p.step = step + 1;
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json line = {{"step", p.step},
                           {"loss", p.loss},
                           {"heatmap", p.heatmap},
                           {"coord", p.coord},
                           {"position", p.position},
                           {"rotation", p.rotation},
                           {"lr_factor", schedule.Factor(step)}};
    const bool validated = p.step % o.eval_every == 0 || p.step == o.steps;
    if (validated) Validate(data, val, o, run, result, p, line);
    log << line.dump() << "\n" << std::flush;
    // The resumable checkpoint after its step's log line: a kill between the two then leaves a line
    // past the checkpoint, which the resumed run drops and redoes, never a step without its line.
    if (validated) SaveCheckpoint(o.out + ".last.safetensors", run.heads, &run.opt, run.info);
    if (progress) progress(p);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.samples_per_s = seconds > 0 ? (o.steps - start) * o.batch / seconds : 0;
  if (result.resumed && result.best.contacts == 0 && result.best.subgoals == 0) {  // kept before the restart
    Run kept(data.features.channels(), o, run.info.config);
    LoadModule(kept.heads, o.out);
    result.best = Evaluate(kept.heads, data.features, data.targets, val);
  }
  return result;
}

void LoadHeads(AffordanceHeads& heads, const std::string& path) {
  const CheckpointInfo info = ReadCheckpointInfo(path);
  if (!info.learner.empty() && info.learner != kLearnerName)
    G2P_FAIL(path, ": a checkpoint of learner '", info.learner, "', not affordance heads (g2p pretrain writes those)");
  LoadModule(heads, path);
}

}  // namespace g2p::affordance
