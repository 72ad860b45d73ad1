// `g2p train`: a policy learner on the first N demos of a demos file, resumable, with a progress
// line, a JSONL log and the resolved configuration beside the policy.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"
#include "core/util/check.h"
#include "experiments/cli/command.h"
#include "learners/policy/learner.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::cli {
namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::string learner, demos, method, affordance, out;
  int num_demos = 0;
  int64_t steps = 0;
  uint64_t seed = 0;
  std::vector<std::string> set;
};

// The demos' task (env_args), its instruction, and the first n demos in file order (so 5 ⊂ 50).
learners::TrainSet ReadTrainSet(const std::string& path, int n) {
  DemosFile f = ReadDemos(path);
  const auto args = nlohmann::json::parse(f.env_args, nullptr, false);
  if (!args.is_object() || !args.contains("task"))
    G2P_FAIL(path, ": data attribute env_args has no \"task\" (expected JSON naming the task replica)");
  learners::TrainSet set;
  set.task = args["task"].get<std::string>();
  set.instruction = tasks::FindTask(set.task).prompt();
  if (n > static_cast<int>(f.demos.size()))
    throw UsageError("--num-demos " + std::to_string(n) + ": " + path + " holds " + std::to_string(f.demos.size()));
  f.demos.resize(n > 0 ? n : f.demos.size());
  set.demos = std::move(f.demos);
  return set;
}

void WriteConfig(const std::string& dir, const TrainArgs& a, const learners::TrainSet& set,
                 learners::Learner& learner) {
  std::string ini = "# g2p train: the resolved configuration of this run\nlearner = " + a.learner +
                    "\ntask = " + set.task + "\ndemos = " + fs::absolute(a.demos).string() +
                    "\nnum_demos = " + std::to_string(set.demos.size()) + "\nseed = " + std::to_string(a.seed) +
                    "\n\n[" + a.learner + "]\n";
  for (const auto& k : learner.config().keys()) ini += k.name + " = " + k.get() + "\n";
  WriteAtomically((fs::path(dir) / "config.ini").string(), [&](const std::string& tmp) { std::ofstream(tmp) << ini; });
}

void PrintProgress(const learners::TrainProgress& p) {
  if (p.step % 10 != 0 && p.step != p.steps) return;
  const double eta = p.samples_per_s > 0 ? (p.steps - p.step) * (p.seconds / std::max<int64_t>(1, p.step)) : 0;
  std::fprintf(stderr, "\rtrain: step %lld/%lld  loss %.4f", static_cast<long long>(p.step),
               static_cast<long long>(p.steps), p.loss);
  for (const auto& [name, v] : p.terms) std::fprintf(stderr, " %s %.4f", name.c_str(), v);
  std::fprintf(stderr, "  %.0f samples/s  ETA %.0f s ", p.samples_per_s, eta);
}

int RunTrain(const po::variables_map& vm) {
  TrainArgs a;
  a.learner = vm["learner"].as<std::string>();
  a.demos = vm["demos"].as<std::string>();
  a.out = vm["out"].as<std::string>();
  a.num_demos = vm["num-demos"].as<int>();
  a.seed = vm["seed"].as<uint64_t>();
  auto learner = learners::MakeLearner(a.learner);
  ConfigSchema& config = learner->config();
  if (!vm["method"].as<std::string>().empty()) config.Set("method", vm["method"].as<std::string>(), "--method");
  if (vm.count("affordance")) config.Set("affordance.checkpoint", vm["affordance"].as<std::string>(), "--affordance");
  if (vm["steps"].as<int64_t>() > 0) config.Set("steps", std::to_string(vm["steps"].as<int64_t>()), "--steps");
  if (vm.count("set"))
    for (const auto& kv : vm["set"].as<std::vector<std::string>>()) config.SetAssignment(kv, "--set");
  const learners::TrainSet set = ReadTrainSet(a.demos, a.num_demos);
  fs::create_directories(a.out);
  WriteConfig(a.out, a, set, *learner);
  const auto t0 = std::chrono::steady_clock::now();
  learner->Train(set, {a.out, a.seed, PrintProgress});
  const std::string policy = (fs::path(a.out) / "policy.safetensors").string();
  learner->Save(policy);
  std::fprintf(stderr, "\n");
  std::printf("trained %s on %zu demos of %s in %.0f s: %s\n", a.learner.c_str(), set.demos.size(), set.task.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), policy.c_str());
  return 0;
}

Command TrainCommand() {
  return {"train", "train a policy learner on task-replica demos (resumable; g2p eval --policy RUN_DIR)",
          [](po::options_description& d, po::positional_options_description&) {
            d.add_options()("learner", po::value<std::string>()->required(), "a registered learner (g2p learners)")(
                "demos", po::value<std::string>()->required(), "robomimic-layout demos file (g2p demos)")(
                "num-demos", po::value<int>()->default_value(0), "use the first N demos in file order (0: all)")(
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
