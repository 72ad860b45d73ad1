// Scoring the affordance heads on cached features: contact PCK at 2/4/8 cells of the 64×64 grid
// (the heatmap's arg-max cell centre against the labelled contact), sub-goal position error and
// geodesic rotation error, and the "predict the image centre" baseline on the same rows.
#pragma once

#include <vector>

#include "learners/affordance/heads.h"

namespace g2p::affordance {

struct AffordanceMetrics {
  int64_t contacts = 0, subgoals = 0;
  double pck2 = 0, pck4 = 0, pck8 = 0;  // fractions of contact rows
  double centre_pck2 = 0, centre_pck4 = 0, centre_pck8 = 0;
  double position_error_m = 0, rotation_error_deg = 0;  // means over sub-goal rows
};

// The image-centre baseline's contact PCK in the pck fields (for printing it as a row); no sub-goal.
AffordanceMetrics CentreBaseline(const AffordanceMetrics& m);

// rows: indices into features [N, C, 16, 16] / targets [N, 16] (feature_cache.h columns).
AffordanceMetrics Evaluate(const AffordanceHeads& heads, const Tensor& features, const Tensor& targets,
                           const std::vector<int64_t>& rows);

// The rows' features and targets as a batch, the targets as the loss wants them.
HeadsTargets GatherTargets(const Tensor& targets, const std::vector<int64_t>& rows, double sigma_cells);

}  // namespace g2p::affordance
