// `g2p tune EXPERIMENT.ini --param KEY=log[LO,HI] ... --objective METRIC`: NLopt proposes, the
// registry evaluates (experiments/tune/tuner.h).
#include <cstdio>
#include <iostream>
#include <optional>

#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/tune/tuner.h"

namespace g2p::cli {
namespace {

struct TuneArgs {
  std::optional<std::string> experiment, objective;
  std::vector<std::string> param, seeds, overlay, set;
  bool maximize = false;
  std::string algo = "LN_BOBYQA", seed_key = "experiment.seeds", store = "runs";
  int budget = 20, jobs = 1;
  double xtol = 1e-3;
  std::optional<std::string> name;
};

void DeclareTune(OptionBinder& o, TuneArgs& a) {
  o.Maybe("experiment", &a.experiment, "experiment file")
      .Repeated("param", &a.param, "KEY=lin[LO,HI] | KEY=log[LO,HI] | KEY=int[LO,HI], one per tuned key")
      .Maybe("objective", &a.objective,
             "success_rate (mean over eval stages) or KIND.FIELD of a stage's result (extract.interval_f1)")
      .Flag("maximize", &a.maximize, "maximise the objective (default: minimise)")
      .Add("algo", &a.algo, "NLopt algorithm: LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, GN_DIRECT_L, GN_CRS2_LM, …")
      .Add("budget", &a.budget, "evaluations at most")
      .Add("xtol", &a.xtol, "stop when a step moves less (unit box)")
      .Repeated("seeds", &a.seeds, "the objective is the mean over these (default: 0)")
      .Add("seed-key", &a.seed_key, "the key each seed is set as (pretrain.seed: the play seed)")
      .Repeated("overlay", &a.overlay, "INI files laid over it")
      .Repeated("set", &a.set, "key=value held fixed")
      .Add("jobs", &a.jobs,
           "stages at once in an evaluation (its seeds run side by side; the cores are divided among them)")
      .Maybe("name", &a.name, "the tune's folder STORE/tunes/NAME (default: the experiment's)")
      .Add("store", &a.store, "results store")
      .Positional("experiment", 1);
}

int RunTune(const TuneArgs& a, const GivenOptions&) {
  tune::Base base;
  if (!a.experiment) throw UsageError("--experiment is required (an experiment INI file)");
  base.file = *a.experiment;
  base.overlays = a.overlay;
  base.sets = a.set;
  tune::TuneOptions o;
  for (const std::string& p : a.param) {
    o.params.push_back(tune::ParseParam(p));
    for (size_t i = 0; i + 1 < o.params.size(); ++i)  // two ranges for one key: which would best.ini hold?
      if (o.params[i].key == o.params.back().key)
        throw UsageError(Str("--param names '", o.params.back().key, "' twice; give each key one range"));
  }
  if (o.params.empty()) throw UsageError("give at least one --param KEY=lin|log|int[LO,HI]");
  if (!a.objective)
    throw UsageError("--objective is required (success_rate, or KIND.FIELD such as extract.interval_f1)");
  o.objective = *a.objective;
  o.maximize = a.maximize;
  o.algorithm = a.algo;
  o.budget = a.budget;
  o.xtol = a.xtol;
  o.seeds = a.seeds;
  if (o.seeds.empty()) o.seeds = {"0"};
  o.seed_key = a.seed_key;
  o.jobs = a.jobs;
  o.name = a.name.value_or("");
  if (o.budget < 1) throw UsageError("--budget must be at least 1");
  if (o.jobs < 1) throw UsageError("--jobs must be at least 1");
  const tune::TuneResult r = tune::Tune(base, a.store, o, std::cerr);
  std::printf("%s\nstopped by %s after %zu evaluations; %s/{report.md, trajectory.png, best.ini}\n",
              tune::WriteTuneReport(r.dir).c_str(), r.stopped.c_str(), r.evaluations.size(), r.dir.c_str());
  return 0;
}

std::vector<Command> TuneCommands() {
  return {BoundCommand<TuneArgs>(
      "tune", "search experiment keys with NLopt, each evaluation a registry run (cached, resumable, reported)",
      DeclareTune, RunTune)};
}

}  // namespace

G2P_REGISTER_COMMANDS(TuneCommands);

}  // namespace g2p::cli
