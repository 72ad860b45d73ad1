#include "learners/policy/training_loop.h"

#include "learners/policy/demo_rows.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/io/step_log.h"
#include "core/nn/module.h"
#include "core/util/check.h"

namespace g2p::learners {

namespace fs = std::filesystem;

// The logged loss of `step` as progress (no timing, no terms): what a run resumed at its end
// reports.
TrainProgress LoggedStep(const std::string& log_path, int64_t step) {
  std::ifstream in(log_path);
  for (std::string text; std::getline(in, text);) {
    const auto line = nlohmann::json::parse(text, nullptr, false);
    if (!line.is_object() || line.value("step", int64_t{-1}) != step) continue;
    TrainProgress p;
    p.step = p.steps = step;
    p.loss = line.value("loss", 0.0);
    return p;
  }
  G2P_FAIL(log_path, ": no line for step ", step, ", the checkpoint's last step (a log cut short?)");
}

void RunTraining(const TrainingRun& run, const TrainOptions& o, Module& state, Optimizer& opt,
                 const std::vector<Var>& params, CheckpointInfo info,
                 const std::function<LossValue(int64_t)>& loss_at, const std::function<void(int64_t)>& after_step) {
  const std::string last = (fs::path(o.out_dir) / "last.safetensors").string();
  fs::create_directories(o.out_dir);
  const auto resumed = ResumeSameRun(last, state, &opt, info);
  const int64_t start = resumed ? resumed->step : 0;
  const std::string log_path = (fs::path(o.out_dir) / "train.jsonl").string();
  // Killed after its last checkpoint, a rerun has no step left to run: it reports the last step
  // as logged, so what the caller records of the run (its final loss) is the uninterrupted run's.
  if (start >= run.steps && o.progress) o.progress(LoggedStep(log_path, run.steps));
  std::ofstream log = OpenStepLog(log_path, start);
  const double clip = run.grad_clip > 0 ? run.grad_clip : std::numeric_limits<double>::infinity();
  const auto t0 = std::chrono::steady_clock::now();
  TrainProgress p;
  p.steps = run.steps;
  for (int64_t step = start; step < run.steps; ++step) {
    const LossValue loss = loss_at(step);
    opt.ZeroGrad();
    loss.total.Backward();
    const double norm = ClipGradNorm(params, clip);
    p.loss = loss.total.value().data()[0];
    if (!std::isfinite(p.loss) || !std::isfinite(norm))
      G2P_FAIL(run.learner, " training step ", step + 1, ": the ", std::isfinite(p.loss) ? "gradient norm" : "loss",
               " is ", std::isfinite(p.loss) ? norm : p.loss, " (non-finite demos or a diverging learning rate?)");
    opt.SetLrFactor(run.schedule.Factor(step));
    opt.Step();
    if (after_step) after_step(step);
    p.step = step + 1;
    p.terms.clear();
    nlohmann::json line = {{"step", p.step}, {"loss", p.loss}};
    for (const auto& [name, value] : loss.terms) {
      p.terms.emplace_back(name, value.value().data()[0]);
      line[name] = p.terms.back().second;
    }
    line["grad_norm"] = norm;
    line["lr_factor"] = run.schedule.Factor(step);
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    p.samples_per_s = (p.step - start) * run.batch / std::max(1e-9, p.seconds);
    log << line.dump() << "\n" << std::flush;
    if (p.step % run.save_every == 0 || p.step == run.steps) {
      info.step = p.step;
      SaveCheckpoint(last, state, &opt, info);
    }
    if (o.progress) o.progress(p);
  }
}

CheckpointInfo RunIdentity(const std::string& learner, const ConfigSchema& schema, uint64_t seed, const TrainSet& data) {
  return {learner,
          schema.Canonical(ConfigSchema::Part::kTraining) + "seed=" + std::to_string(seed) +
              "\ndemos_content_hash=" + DemosContentHash(data) + "\n",
          "", 0, {}};
}

}  // namespace g2p::learners
