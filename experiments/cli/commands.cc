// The command registry, generated usage lines, and `g2p bench`.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>

#include "core/util/check.h"
#include "experiments/bench/core_workloads.h"
#include "experiments/bench/data_workloads.h"
#include "experiments/bench/kitchen_workloads.h"
#include "experiments/bench/learner_workloads.h"
#include "experiments/bench/render_workloads.h"
#include "experiments/bench/sim_workloads.h"
#include "experiments/cli/command.h"

namespace g2p::cli {
namespace {

int RunBench(const po::variables_map& vm) {
  const double seconds = vm["seconds"].as<double>();
  if (!(seconds > 0)) throw UsageError("--seconds must be positive, got " + CanonicalDouble(seconds));
  const std::string suite = vm["suite"].as<std::string>();
  if (!vm["only"].as<std::string>().empty() && suite != "core" && suite != "learners")
    throw UsageError("--only selects workloads of bench core and bench learners; bench " + suite +
                     " runs all of its own");
  if (suite == "kitchen") {
    const bench::KitchenResults r = bench::RunKitchenWorkloads(vm["seconds"].as<double>());
    std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
    return 0;
  }
  if (suite == "render") {
    const bench::RenderResults r = bench::RunRenderWorkloads(vm["seconds"].as<double>());
    std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
    return 0;
  }
  if (suite == "learners") {
    bench::LearnerResults r;
    try {
      r = bench::RunLearnerWorkloads(vm["seconds"].as<double>(), vm["only"].as<std::string>());
    } catch (const Error& e) {
      throw UsageError(e.what());
    }
    std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
    return 0;
  }
  if (suite == "data") {
    bench::DataOptions o;
    o.hours = vm["hours"].as<std::vector<double>>();
    o.player_minutes = vm["player-minutes"].as<double>();
    o.pretrain_steps = vm["pretrain-steps"].as<int64_t>();
    o.backbone = vm["backbone"].as<std::string>();
    o.dir = vm.count("out") ? vm["out"].as<std::string>() : "";
    o.keep = vm.count("keep") > 0;
    o.threads = vm["threads"].as<int>();
    if (!(o.player_minutes > 0) || o.pretrain_steps <= 0)
      throw UsageError("--player-minutes and --pretrain-steps must be positive");
    if (o.dir.empty()) throw UsageError("bench data needs --out (a folder that does not exist yet)");
    const std::vector<bench::DataRun> r = bench::RunDataWorkloads(o);
    std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
    return 0;
  }
  for (const char* option : {"out", "keep"})
    if (vm.count(option)) throw UsageError(Str("--", option, " is an option of bench data only"));
  if (suite == "sim") {
    const bench::SimResults r = bench::RunSimWorkloads(vm["seconds"].as<double>());
    std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
    return 0;
  }
  if (suite != "core") {
    FailUnknownName("bench suite", suite, {"core", "data", "kitchen", "learners", "render", "sim"});
  }
  bench::CoreResults r;
  try {
    r = bench::RunCoreWorkloads(vm["seconds"].as<double>(), vm["only"].as<std::string>());
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
  return 0;
}


Command BenchCommand() {
  return {"bench", "measure throughput of a subsystem (suites: core, data, kitchen, learners, render, sim)",
          [](po::options_description& d, po::positional_options_description& p) {
            d.add_options()("suite", po::value<std::string>()->required(), "what to measure: core, data, kitchen, learners, render, sim")(
                "json", "print one JSON object instead of a table")(
                "seconds", po::value<double>()->default_value(3.0), "minimum timed seconds per workload")(
                "only", po::value<std::string>()->default_value(""), "run the workloads whose JSON key starts with this (core: one key)")(
                "hours", po::value<std::vector<double>>()->multitoken()->default_value({1, 2, 10}, "1 2 10"),
                "data: hours of play to measure the pipeline at, increasing")(
                "player-minutes", po::value<double>()->default_value(30), "data: minutes per simulated player")(
                "pretrain-steps", po::value<int64_t>()->default_value(200), "data: pre-training steps (fixed across amounts)")(
                "backbone", po::value<std::string>()->default_value("embedded"), "data: the features' backbone")(
                "out", po::value<std::string>(), "data: folder for the runs (must not exist)")(
                "keep", "data: keep the runs' data (default: removed once measured)");
            p.add("suite", 1);
          },
          RunBench};
}

}  // namespace

OutputLock FileOutput(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw UsageError("--" + option + " " + path +
                     " is a folder; this output is a file: name one inside it or beside it");
  return OutputLock::File(path);
}

std::vector<Setting> Settings(const po::variables_map& vm, const std::string& option) {
  return SettingsOf(vm.count(option) ? vm[option].as<std::vector<std::string>>() : std::vector<std::string>{}, option);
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
