// The kinds of stage a plan is made of, in one registry: a kind's place in the listings (the dry
// run's per-kind lines, in pipeline order: registration order), its time estimate before a store
// has timed one, and whether it belongs to one grid cell (train, eval: scheduled after the shared
// stages that feed many cells, so every task's demos are ready early). Adding a kind: an entry
// here, and in plan.cc the Add call that builds its key (what it depends on) and its run function.
#pragma once

#include <string>

#include "core/util/registry.h"

namespace g2p::registry {

struct StageKind {
  // Seconds per unit of the stage's work, measured on a 2-core machine (the units: a minute of
  // play for play, extract, features and analyze; a sample for pretrain and train; a demo; a
  // rollout for eval; a task evaluated on for prior; a step for probe).
  double seconds_per_unit;
  bool per_cell;
};

const Registry<StageKind>& StageKinds();  // Get(name) refuses an unknown kind, naming the kinds

// The estimate of a KIND/LEARNER key (a training's seconds per sample, an evaluation's per rollout
// for that learner: `g2p bench learners` at 2 threads), or of a kind; −1 when there is none.
double DefaultRate(const std::string& key);

}  // namespace g2p::registry
