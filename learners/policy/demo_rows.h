// The training rows of a demos set, shared by the learners: every step's encoded observation,
// the action it recorded (as a pose target when the learner predicts targets), and the rows its
// demo starts and ends at, so a learner can draw windows of steps (an action chunk, an
// observation history) that repeat the first or last step past the demo's ends.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "learners/policy/observation.h"
#include "learners/policy/pose_targets.h"

namespace g2p::learners {

struct DemoRows {
  EncodedDemos encoded;
  std::vector<Action> actions;                    // per row
  std::vector<int64_t> demo_first, demo_last;     // per row: its demo's first and last row
  int64_t size() const { return static_cast<int64_t>(actions.size()); }
  // Row r + k, clamped to r's demo.
  int64_t Offset(int64_t r, int64_t k) const { return std::clamp(r + k, demo_first[r], demo_last[r]); }
  std::vector<double> ProprioMatrix() const;  // size() × kProprioDim, for fitting a normaliser
  std::vector<double> ActionMatrix() const;   // size() × kActionDim
  std::vector<double> StateMatrix() const;    // the privileged state's rows, when encoded
};

// pose: predict targets (PoseTargets::ToTarget of each recorded Δ from the hand's pose) or,
// null, the recorded actions.
DemoRows MakeDemoRows(const TrainSet& data, const ObservationEncoder& encoder, bool full_features,
                      const PoseReference* pose, bool privileged_state);

// The demos' content (actions, proprio, images, instruction) as a hex hash, so a resumed run
// checks it trains on the same data.
std::string DemosContentHash(const TrainSet& data);

}  // namespace g2p::learners
