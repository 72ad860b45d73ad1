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

  // Better by contact PCK@8, ties (PCK 0 early in training, say) broken by the sub-goal error, so
  // the first validation is not the best merely for being first.
  bool Improves(const AffordanceMetrics& m) const {
    return m.pck8 > best || (m.pck8 == best && m.position_error_m < best_position);
  }

  Run(int64_t channels, const PretrainOptions& o, std::string config)
      : init(o.seed, 1), heads(channels, init), opt({{"heads", heads.Parameters(), o.lr, o.weight_decay}}) {
    info.learner = kLearnerName;
    info.config = std::move(config);
  }
};

// Resumes from `last` if it holds this run; refuses a checkpoint of another run.
bool Resume(const std::string& last, Run& run, PretrainResult& result) {
  const auto stored = ResumeSameRun(last, run.heads, &run.opt, run.info);
  if (!stored) return false;
  run.info = *stored;
  run.best = std::stod(run.info.extra.at("best_val_pck8"));
  if (run.info.extra.count("best_val_position_m"))
    run.best_position = std::stod(run.info.extra.at("best_val_position_m"));
  result.best_step = std::stoll(run.info.extra.at("best_step"));
  result.resumed = true;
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

// Validation, the best checkpoint (o.out) when it improves, and the resumable one (OUT.last).
void Validate(const CachedSet& data, const std::vector<int64_t>& val, const PretrainOptions& o, Run& run,
              PretrainResult& result, PretrainProgress& p, nlohmann::json& line) {
  const AffordanceMetrics m = Evaluate(run.heads, data.features, data.targets, val);
  p.val_pck8 = m.pck8;
  line["val"] = MetricsJson(m);
  run.info.step = p.step;
  if (run.Improves(m)) {
    run.best = m.pck8;
    run.best_position = m.position_error_m;
    result.best = m;
    result.best_step = p.step;
    CheckpointInfo best = run.info;
    best.extra = {{"val_pck8", std::to_string(m.pck8)}, {"channels", std::to_string(data.features.channels())}};
    SaveCheckpoint(o.out, run.heads, nullptr, best);
  }
  run.info.extra = {{"best_val_pck8", Exact(run.best)},
                    {"best_val_position_m", Exact(run.best_position)},
                    {"best_step", std::to_string(result.best_step)}};
  SaveCheckpoint(o.out + ".last.safetensors", run.heads, &run.opt, run.info);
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
  Run run(data.features.channels(), o, PretrainConfig(data, o));
  const int64_t start = Resume(o.out + ".last.safetensors", run, result) ? run.info.step : 0;
  const Schedule schedule{Schedule::Kind::kWarmupCosine, o.warmup, o.steps};
  std::ofstream log = OpenStepLog(o.out + ".jsonl", start);
  const auto t0 = std::chrono::steady_clock::now();
  PretrainProgress p;
  p.steps = o.steps;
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
    if (p.step % o.eval_every == 0 || p.step == o.steps) Validate(data, val, o, run, result, p, line);
    log << line.dump() << "\n" << std::flush;
    if (progress) progress(p);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.samples_per_s = seconds > 0 ? (o.steps - start) * o.batch / seconds : 0;
  if (result.resumed && result.best.contacts == 0) {  // the best was found before the restart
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
