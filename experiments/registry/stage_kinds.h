// The kinds of stage a plan is made of, in one table: a kind's place in the listings (the dry
// run's per-kind lines, in pipeline order), its time estimate before a store has timed one, and
// whether it belongs to one grid cell (train, eval: scheduled after the shared stages that feed
// many cells, so every task's demos are ready early). Adding a kind: an entry here, and in
// plan.cc the Add call that builds its key (what it depends on) and its run function.
#pragma once

#include <string>
#include <vector>

namespace g2p::registry {

struct StageKind {
  std::string name;
  double seconds_per_unit;  // measured on a 2-core machine; a stage's work is in these units
  bool per_cell;
  std::string unit;  // what a unit of the stage's work is, for people
};

const std::vector<StageKind>& StageKinds();          // in pipeline order
const StageKind& FindStageKind(const std::string&);  // throws naming the kinds

// The estimate of a KIND/LEARNER key (a training's seconds per sample, an evaluation's per rollout
// for that learner: `g2p bench learners` at 2 threads), or of a kind; −1 when there is none.
double DefaultRate(const std::string& key);

}  // namespace g2p::registry
