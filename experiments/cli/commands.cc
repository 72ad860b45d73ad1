// The table of `g2p` commands.
#include <iostream>

#include "core/util/check.h"
#include "experiments/bench/core_workloads.h"
#include "experiments/bench/kitchen_workloads.h"
#include "experiments/bench/render_workloads.h"
#include "experiments/bench/sim_workloads.h"
#include "experiments/cli/command.h"

namespace g2p::cli {
namespace {

int RunBench(const po::variables_map& vm) {
  const std::string suite = vm["suite"].as<std::string>();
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
  if (suite == "sim") {
    const bench::SimResults r = bench::RunSimWorkloads(vm["seconds"].as<double>());
    std::cout << (vm.count("json") ? bench::ToJson(r) + "\n" : bench::ToTable(r));
    return 0;
  }
  if (suite != "core") {
    const std::string guess = DidYouMean(suite, {"core", "kitchen", "render", "sim"});
    throw UsageError("unknown bench suite '" + suite + "'." + (guess.empty() ? "" : " Did you mean '" + guess + "'?") +
                     " Available: core, kitchen, render, sim.");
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

}  // namespace

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = [] {
    std::vector<Command> all = {
        {"bench", "measure throughput of a subsystem (suites: core, kitchen, render, sim)",
         "g2p bench SUITE [--threads N] [--json] [--seconds S] [--only KEY]",
         [](po::options_description& d, po::positional_options_description& p) {
           d.add_options()("suite", po::value<std::string>()->required(),
                           "what to measure: core, kitchen, render, sim")(
               "json", "print one JSON object instead of a table")("seconds", po::value<double>()->default_value(3.0),
                                                                   "minimum timed seconds per workload")(
               "only", po::value<std::string>()->default_value(""), "run one workload, by its JSON key");
           p.add("suite", 1);
         },
         RunBench},
    };
    for (auto& c : KitchenCommands()) all.push_back(std::move(c));
    all.push_back(RenderCommand());
    all.push_back(ExtractCommand());
    all.push_back(AnalyzeCommand());
    for (Command& c : RobotCommands()) all.push_back(std::move(c));
    for (Command& c : AffordanceCommands()) all.push_back(std::move(c));
    all.push_back(ReproduceCommand());
    return all;
  }();
  return commands;
}

}  // namespace g2p::cli
