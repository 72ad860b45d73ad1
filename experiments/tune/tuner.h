// `g2p tune`: derivative-free search over any experiment key with NLopt, each evaluation of the
// objective being registry runs of the experiment with the proposed values (one per seed, the
// objective their mean), so evaluations are cached in the results store, resumable and reported
// like any run. NLopt works in the unit box; each parameter maps it linearly, logarithmically, or
// linearly and rounded (integer keys, whose repeats come from the cache). A tune is recorded in
// STORE/tunes/NAME/: tune.json (what is tuned), evaluations.jsonl (one line per evaluation),
// best.ini (the best point as an overlay `g2p run` accepts), report.md and trajectory.png. A killed
// tune resumes by replaying NLopt, which is deterministic, against the recorded evaluations.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace g2p::tune {

struct Param {
  enum class Scale { kLinear, kLog, kInteger } scale = Scale::kLinear;
  std::string key;  // an experiment key, as --set takes it ("act.lr")
  double lo = 0, hi = 1;
  // The key's value at u ∈ [0, 1], as the text --set receives (integers rounded).
  std::string ValueAt(double u) const;
};

// "KEY=lin[LO,HI]", "KEY=log[LO,HI]" or "KEY=int[LO,HI]"; throws naming what is wrong.
Param ParseParam(const std::string& spec);

struct TuneOptions {
  std::vector<Param> params;
  std::string objective;  // "success_rate" (the mean over eval stages) or "KIND.FIELD" (e.g. extract.interval_f1)
  bool maximize = false;
  std::string algorithm = "LN_BOBYQA";  // any NLopt algorithm name without its NLOPT_ prefix
  int budget = 20;                      // evaluations at most
  double xtol = 1e-3;                   // in the unit box; local algorithms stop below it
  std::vector<std::string> seeds = {"0"};
  std::string seed_key = "experiment.seeds";  // the key each seed is set as (pretrain.seed: play seeds)
  int jobs = 1;                               // stages at once in an evaluation (its seeds run side by side)
  std::string name;                           // STORE/tunes/NAME (default: the experiment's name)
};

// The experiment being tuned: its file, overlays and settings, as `g2p run` takes them.
struct Base {
  std::string file;
  std::vector<std::string> overlays, sets;
};

struct Evaluation {
  std::vector<std::string> values;  // per parameter
  std::vector<double> per_seed;
  double objective = 0;  // the mean over seeds
  bool cached = false;   // from an earlier run of this tune
};

struct TuneResult {
  std::vector<Evaluation> evaluations;
  int best = -1;
  std::string stopped;  // NLopt's reason
  std::string dir;      // STORE/tunes/NAME
};

TuneResult Tune(const Base& base, const std::string& store, const TuneOptions& o, std::ostream& progress);

// report.md, trajectory.png and best.ini of a tune's folder, from its records; returns the Markdown.
std::string WriteTuneReport(const std::string& dir);

}  // namespace g2p::tune
