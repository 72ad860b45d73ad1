// `g2p train`: a policy learner on the first N demos of a demos file, resumable, with a progress
// line, a JSONL log and the resolved configuration beside the policy.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/util/check.h"
#include "core/util/config.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/pipeline/policy_stages.h"

namespace g2p::cli {
namespace {

void PrintProgress(const learners::TrainProgress& p) {
  if (p.step % 10 != 0 && p.step != p.steps) return;
  const double eta = p.samples_per_s > 0 ? (p.steps - p.step) * (p.seconds / std::max<int64_t>(1, p.step)) : 0;
  char buf[64];
  std::string line = Str("train: step ", p.step, "/", p.steps);
  std::snprintf(buf, sizeof buf, "  loss %.4f", p.loss);
  line += buf;
  for (const auto& [name, v] : p.terms) {
    std::snprintf(buf, sizeof buf, " %.4f", v);
    line += " " + name + buf;
  }
  std::snprintf(buf, sizeof buf, "  %.0f samples/s  ETA %.0f s ", p.samples_per_s, eta);
  ShowProgress(line + buf);
}

// The learner's own keys go through --set (and --method, --steps, --affordance for the common
// ones), each set by the learner's schema with its checks.
struct TrainArgs {
  std::string learner, method, out;
  std::vector<std::string> demos, set;
  std::optional<std::string> affordance;
  int num_demos = 0;
  int64_t steps = 0;
  uint64_t seed = 0;
};

void DeclareTrain(OptionBinder& o, TrainArgs& a) {
  o.Required("learner", &a.learner, "a registered learner (g2p learners)")
      .Required("demos", &a.demos, "robomimic-layout demos file (g2p demos); several files train one multi-task model")
      .Add("num-demos", &a.num_demos, "use the first N demos of each file (0: all)")
      .Add("method", &a.method, "target_only, scratch or ours")
      .Maybe("affordance", &a.affordance, "pre-trained heads for method ours (g2p pretrain)")
      .Add("steps", &a.steps, "optimiser steps (0: the learner's default)")
      .Add("seed", &a.seed, "initialisation, batches, dropout")
      .Repeated("set", &a.set, "key=value for any learner key")
      .Required("out", &a.out, "run directory (resumes what is there)");
}

int RunTrain(const TrainArgs& a, const GivenOptions&) {
  pipeline::TrainRequest r;
  r.learner = a.learner;
  r.demos = a.demos;
  RefuseRepeatedInputs(r.demos);
  r.out = a.out;
  r.num_demos = a.num_demos;
  r.seed = a.seed;
  if (r.num_demos < 0) throw UsageError("--num-demos must be 0 (all) or positive");
  if (!a.method.empty()) r.keys.push_back({"method", a.method, "--method"});
  if (a.affordance) r.keys.push_back({"affordance.checkpoint", *a.affordance, "--affordance"});
  if (a.steps < 0) throw UsageError("--steps must be 0 (the learner's default) or positive");
  if (a.steps > 0) r.keys.push_back({"steps", std::to_string(a.steps), "--steps"});
  for (Setting& s : SettingsOf(a.set)) r.keys.push_back(std::move(s));
  // Heads are for method ours: with another they would be recorded in the run and never read.
  std::string method;
  for (const Setting& k : r.keys)
    if (k.key == "method") method = k.value;
  if (a.affordance && method != "ours")
    throw UsageError("--affordance gives pre-trained heads to method ours; add --method ours, or drop --affordance");
  // What the run directory receives must not be what training reads (heads given as
  // RUN/policy.safetensors with --out RUN would be replaced by the policy trained from them).
  std::vector<std::string> inputs = r.demos;
  for (const Setting& k : r.keys)
    if (k.key == "affordance.checkpoint") inputs.push_back(k.value);
  std::vector<std::string> outputs;
  for (const char* f : {"policy.safetensors", "last.safetensors", "config.ini", "train.jsonl"})
    outputs.push_back((std::filesystem::path(r.out) / f).string());
  RefuseOverwritingInputs(outputs, inputs);
  const OutputLock lock = OutputLock::Folder(r.out);
  const pipeline::TrainSummary s = pipeline::TrainPolicy(r, PrintProgress);
  EndProgress();
  std::printf("trained %s on %zu demos of %s in %.0f s: %s (run %s)\n", r.learner.c_str(), s.demos, s.task.c_str(),
              s.seconds, s.policy.c_str(), s.trained_by.c_str());
  return 0;
}

Command TrainCommand() {
  return BoundCommand<TrainArgs>("train",
                                 "train a policy learner on task-replica demos (resumable; g2p eval --policy RUN_DIR)",
                                 DeclareTrain, RunTrain);
}

}  // namespace

G2P_REGISTER_COMMANDS(TrainCommand);

}  // namespace g2p::cli
