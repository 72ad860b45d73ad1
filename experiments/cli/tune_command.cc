// `g2p tune EXPERIMENT.ini --param KEY=log[LO,HI] ... --objective METRIC`: NLopt proposes, the
// registry evaluates (experiments/tune/tuner.h).
#include <cstdio>
#include <iostream>

#include "experiments/cli/command.h"
#include "experiments/tune/tuner.h"

namespace g2p::cli {
namespace {

int RunTune(const po::variables_map& vm) {
  tune::Base base;
  base.file = Required<std::string>(vm, "experiment", "(an experiment INI file)");
  base.overlays = Strings(vm, "overlay");
  base.sets = Strings(vm, "set");
  tune::TuneOptions o;
  for (const std::string& p : Strings(vm, "param")) {
    o.params.push_back(tune::ParseParam(p));
    for (size_t i = 0; i + 1 < o.params.size(); ++i)  // two ranges for one key: which would best.ini hold?
      if (o.params[i].key == o.params.back().key)
        throw UsageError(Str("--param names '", o.params.back().key, "' twice; give each key one range"));
  }
  if (o.params.empty()) throw UsageError("give at least one --param KEY=lin|log|int[LO,HI]");
  o.objective = Required<std::string>(vm, "objective", "(success_rate, or KIND.FIELD such as extract.interval_f1)");
  o.maximize = vm.count("maximize") > 0;
  o.algorithm = vm["algo"].as<std::string>();
  o.budget = vm["budget"].as<int>();
  o.xtol = vm["xtol"].as<double>();
  o.seeds = Strings(vm, "seeds");
  if (o.seeds.empty()) o.seeds = {"0"};
  o.seed_key = vm["seed-key"].as<std::string>();
  o.jobs = vm["jobs"].as<int>();
  o.name = vm.count("name") ? vm["name"].as<std::string>() : "";
  if (o.budget < 1) throw UsageError("--budget must be at least 1");
  if (o.jobs < 1) throw UsageError("--jobs must be at least 1");
  const tune::TuneResult r = tune::Tune(base, vm["store"].as<std::string>(), o, std::cerr);
  std::printf("%s\nstopped by %s after %zu evaluations; %s/{report.md, trajectory.png, best.ini}\n",
              tune::WriteTuneReport(r.dir).c_str(), r.stopped.c_str(), r.evaluations.size(), r.dir.c_str());
  return 0;
}

std::vector<Command> TuneCommands() {
  return {{"tune", "search experiment keys with NLopt, each evaluation a registry run (cached, resumable, reported)",
           [](po::options_description& d, po::positional_options_description& p) {
             d.add_options()("experiment", po::value<std::string>(), "experiment file")(
                 "param", po::value<std::vector<std::string>>()->multitoken(),
                 "KEY=lin[LO,HI] | KEY=log[LO,HI] | KEY=int[LO,HI], one per tuned key")(
                 "objective", po::value<std::string>(),
                 "success_rate (mean over eval stages) or KIND.FIELD of a stage's result (extract.interval_f1)")(
                 "maximize", "maximise the objective (default: minimise)")(
                 "algo", po::value<std::string>()->default_value("LN_BOBYQA"),
                 "NLopt algorithm: LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, GN_DIRECT_L, GN_CRS2_LM, …")(
                 "budget", po::value<int>()->default_value(20), "evaluations at most")(
                 "xtol", po::value<double>()->default_value(1e-3), "stop when a step moves less (unit box)")(
                 "seeds", po::value<std::vector<std::string>>()->multitoken(),
                 "the objective is the mean over these (default: 0)")(
                 "seed-key", po::value<std::string>()->default_value("experiment.seeds"),
                 "the key each seed is set as (pretrain.seed: the play seed)")(
                 "overlay", po::value<std::vector<std::string>>()->multitoken(), "INI files laid over it")(
                 "set", po::value<std::vector<std::string>>()->multitoken(), "key=value held fixed")(
                 "jobs", po::value<int>()->default_value(1),
                 "stages at once in an evaluation (its seeds run side by side; the cores are divided among them)")(
                 "name", po::value<std::string>(), "the tune's folder STORE/tunes/NAME (default: the experiment's)")(
                 "store", po::value<std::string>()->default_value("runs"), "results store");
             p.add("experiment", 1);
           },
           RunTune}};
}

}  // namespace

G2P_REGISTER_COMMANDS(TuneCommands);

}  // namespace g2p::cli
