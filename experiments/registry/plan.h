// An experiment as a graph of stages with content-addressed outputs. Gameplay side:
// play → extract → features → pretrain; task side: demos → train → eval. A stage's key is the
// canonical text of exactly the settings it depends on plus its inputs' hashes, and its output
// directory is STORE/stages/KIND/HASH, so experiments and grid cells that share a pre-training or
// a demos file share the stage, and a changed key reruns only what depends on it.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/registry/experiment.h"

namespace g2p::registry {

// What a running stage is given: its (temporary) output directory, its inputs' directories, a
// log, and the number of threads it may use.
struct StageContext {
  std::string dir;
  std::vector<std::string> inputs;  // the output directories of the stage's deps, in order
  std::ostream* log = nullptr;
};

struct Stage {
  std::string kind;   // an entry of StageKinds(): play, extract, features, pretrain, demos, train, eval, …
  std::string label;  // for people: "train act bottle_on_cabinet ours n5 s0"
  std::string key;    // canonical text of what it depends on
  std::string hash;   // HashHex(key)
  std::vector<int> deps;
  double work = 0;         // units the time estimate scales with (samples trained, rollouts, …)
  bool resumable = false;  // a partial output resumes (training) instead of starting over
  std::function<nlohmann::json(const StageContext&)> run;  // returns the stage's result
  // What its time estimate is kept under: its kind, or KIND/LEARNER for a training or evaluation
  // (a Diffusion Policy trains a sample 3× faster than ACT with injection, and evaluates 20× slower).
  std::string rate_key = "";
};

// One cell of the grid and the stages that produce its numbers.
struct Cell {
  std::string task, learner, variant, method, ablation;
  int demos = 0;
  uint64_t seed = 0;
  int train = -1, eval = -1;  // stage indices
  std::string Path() const;   // task/learner/variant/nN/seedS
};

struct Plan {
  std::vector<Stage> stages;
  std::vector<Cell> cells;
  int analysis = -1;  // the analyze stage, when the experiment asks for it
  int prior = -1;     // the prior stage, when the experiment asks for it
};

Plan BuildPlan(const Experiment& e);

// The union of several plans as one, so one run schedules all of them at once (a tune's seeds in
// parallel): a stage several plans share (same kind and hash) appears once, dependencies and cells
// re-indexed; the plans' analysis stages are kept as stages, but the union has none of its own.
Plan MergePlans(const std::vector<Plan>& plans);

// STORE/stages/KIND/HASH
std::string StageDir(const std::string& store, const std::string& kind, const std::string& hash);
std::string StageDir(const std::string& store, const Stage& s);

}  // namespace g2p::registry
