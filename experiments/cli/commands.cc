// The command registry, generated usage lines, and `g2p bench`.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <optional>

#include "core/util/check.h"
#include "experiments/bench/core_workloads.h"
#include "experiments/bench/data_workloads.h"
#include "experiments/bench/kitchen_workloads.h"
#include "experiments/bench/learner_workloads.h"
#include "experiments/bench/render_workloads.h"
#include "experiments/bench/sim_workloads.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"

namespace g2p::cli {
namespace {

struct BenchArgs {
  std::string suite, only, backbone = "embedded";
  bool json = false, keep = false;
  double seconds = 3.0, player_minutes = 30;
  std::vector<double> hours = {1, 2, 10};
  int64_t pretrain_steps = 200;
  std::optional<std::string> out;
};

void DeclareBench(OptionBinder& o, BenchArgs& a) {
  o.Required("suite", &a.suite, "what to measure: core, data, kitchen, learners, render, sim")
      .Flag("json", &a.json, "print one JSON object instead of a table")
      .Add("seconds", &a.seconds, "minimum timed seconds per workload")
      .Add("only", &a.only, "run the workloads whose JSON key starts with this (core: one key)")
      .Add("hours", &a.hours, "data: hours of play to measure the pipeline at, increasing")
      .Add("player-minutes", &a.player_minutes, "data: minutes per simulated player")
      .Add("pretrain-steps", &a.pretrain_steps, "data: pre-training steps (fixed across amounts)")
      .Add("backbone", &a.backbone, "data: the features' backbone")
      .Maybe("out", &a.out, "data: folder for the runs (must not exist)")
      .Flag("keep", &a.keep, "data: keep the runs' data (default: removed once measured)")
      .Positional("suite", 1);
}

// One suite's results, as a table or JSON.
template <typename Results>
int Print(const Results& r, bool json) {
  std::cout << (json ? bench::ToJson(r) + "\n" : bench::ToTable(r));
  return 0;
}

int RunDataBench(const BenchArgs& a, int threads) {
  bench::DataOptions o;
  o.hours = a.hours;
  o.player_minutes = a.player_minutes;
  o.pretrain_steps = a.pretrain_steps;
  o.backbone = a.backbone;
  o.dir = a.out.value_or("");
  o.keep = a.keep;
  o.threads = threads;
  if (!(o.player_minutes > 0) || o.pretrain_steps <= 0)
    throw UsageError("--player-minutes and --pretrain-steps must be positive");
  if (o.dir.empty()) throw UsageError("bench data needs --out (a folder that does not exist yet)");
  return Print(bench::RunDataWorkloads(o), a.json);
}

int RunBench(const BenchArgs& a, const GivenOptions& given) {
  const double seconds = a.seconds;
  if (!(seconds > 0)) throw UsageError("--seconds must be positive, got " + CanonicalDouble(seconds));
  const std::string& suite = a.suite;
  if (!a.only.empty() && suite != "core" && suite != "learners")
    throw UsageError("--only selects workloads of bench core and bench learners; bench " + suite +
                     " runs all of its own");
  if (suite == "kitchen") return Print(bench::RunKitchenWorkloads(seconds), a.json);
  if (suite == "render") return Print(bench::RunRenderWorkloads(seconds), a.json);
  if (suite == "data") return RunDataBench(a, given.Threads());
  if (a.out || a.keep) throw UsageError(Str("--", a.out ? "out" : "keep", " is an option of bench data only"));
  if (suite == "sim") return Print(bench::RunSimWorkloads(seconds), a.json);
  if (suite != "core" && suite != "learners")
    FailUnknownName("bench suite", suite, {"core", "data", "kitchen", "learners", "render", "sim"});
  try {  // an unknown --only names no workload: a usage error
    return suite == "core" ? Print(bench::RunCoreWorkloads(seconds, a.only), a.json)
                           : Print(bench::RunLearnerWorkloads(seconds, a.only), a.json);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
}

Command BenchCommand() {
  return BoundCommand<BenchArgs>(
      "bench", "measure throughput of a subsystem (suites: core, data, kitchen, learners, render, sim)", DeclareBench,
      RunBench);
}

}  // namespace

OutputLock FileOutput(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw UsageError("--" + option + " " + path +
                     " is a folder; this output is a file: name one inside it or beside it");
  return OutputLock::File(path);
}

std::vector<Setting> SettingsOf(const std::vector<std::string>& assignments, const std::string& option) {
  std::vector<Setting> out;
  for (const auto& kv : assignments) {
    const auto [key, value] = SplitAssignment(kv, "--" + option);
    out.push_back({key, value, "--" + option});
  }
  return out;
}

namespace {
bool progress_open = false;  // written by the command's own thread only (progress callbacks lock)
}  // namespace

void ShowProgress(const std::string& line) {
  std::cerr << '\r' << line << std::flush;
  progress_open = true;
}

void EndProgress() {
  if (progress_open) std::cerr << '\n' << std::flush;
  progress_open = false;
}

Registry<Command>& Commands() {
  static Registry<Command> commands("command");
  return commands;
}

CommandRegistrar::CommandRegistrar(std::vector<Command> commands) {
  for (Command& c : commands) {
    const std::string name = c.name;  // Add takes the entry by value: read the name before the move
    Commands().Add(name, std::move(c));
  }
}

std::string Synopsis(const std::string& name, const po::options_description& desc,
                     const po::positional_options_description& positional) {
  std::string s = "g2p " + name;
  std::vector<std::string> positional_names;
  for (unsigned i = 0; i < positional.max_total_count() && i < 8; ++i) {
    const std::string& p = positional.name_for_position(i);
    if (positional_names.empty() || positional_names.back() != p) positional_names.push_back(p);
  }
  const bool unbounded = positional.max_total_count() > 8;
  const auto placeholder = [](std::string n) {
    for (char& c : n) c = c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return n;
  };
  for (const auto& p : positional_names)
    s += " " + placeholder(p) + (unbounded && p == positional_names.back() ? " ..." : "");
  for (const auto& o : desc.options()) {
    const std::string& n = o->long_name();
    if (n == "help" || std::find(positional_names.begin(), positional_names.end(), n) != positional_names.end())
      continue;
    const auto* sem = o->semantic().get();
    const std::string arg = sem->max_tokens() > 0 ? " " + placeholder(n) : "";
    s += sem->is_required() ? " --" + n + arg : " [--" + n + arg + "]";
  }
  return s;
}

G2P_REGISTER_COMMANDS(BenchCommand);

}  // namespace g2p::cli
