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

int RunTrain(const po::variables_map& vm) {
  pipeline::TrainRequest r;
  r.learner = vm["learner"].as<std::string>();
  r.demos = vm["demos"].as<std::vector<std::string>>();
  RefuseRepeatedInputs(r.demos);
  r.out = vm["out"].as<std::string>();
  r.num_demos = vm["num-demos"].as<int>();
  r.seed = vm["seed"].as<uint64_t>();
  if (r.num_demos < 0) throw UsageError("--num-demos must be 0 (all) or positive");
  if (!vm["method"].as<std::string>().empty()) r.keys.push_back({"method", vm["method"].as<std::string>(), "--method"});
  if (vm.count("affordance")) r.keys.push_back({"affordance.checkpoint", vm["affordance"].as<std::string>(), "--affordance"});
  if (vm["steps"].as<int64_t>() < 0) throw UsageError("--steps must be 0 (the learner's default) or positive");
  if (vm["steps"].as<int64_t>() > 0) r.keys.push_back({"steps", std::to_string(vm["steps"].as<int64_t>()), "--steps"});
  for (Setting& s : Settings(vm)) r.keys.push_back(std::move(s));
  // Heads are for method ours: with another they would be recorded in the run and never read.
  std::string method;
  for (const Setting& k : r.keys)
    if (k.key == "method") method = k.value;
  if (vm.count("affordance") && method != "ours")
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
  return {"train", "train a policy learner on task-replica demos (resumable; g2p eval --policy RUN_DIR)",
          [](po::options_description& d, po::positional_options_description&) {
            d.add_options()("learner", po::value<std::string>()->required(), "a registered learner (g2p learners)")(
                "demos", po::value<std::vector<std::string>>()->multitoken()->required(),
                "robomimic-layout demos file (g2p demos); several files train one multi-task model")(
                "num-demos", po::value<int>()->default_value(0), "use the first N demos of each file (0: all)")(
                "method", po::value<std::string>()->default_value(""), "target_only, scratch or ours")(
                "affordance", po::value<std::string>(), "pre-trained heads for method ours (g2p pretrain)")(
                "steps", po::value<int64_t>()->default_value(0), "optimiser steps (0: the learner's default)")(
                "seed", po::value<uint64_t>()->default_value(0), "initialisation, batches, dropout")(
                "set", po::value<std::vector<std::string>>()->multitoken(), "key=value for any learner key")(
                "out", po::value<std::string>()->required(), "run directory (resumes what is there)");
          },
          RunTrain};
}

}  // namespace

G2P_REGISTER_COMMANDS(TrainCommand);

}  // namespace g2p::cli
