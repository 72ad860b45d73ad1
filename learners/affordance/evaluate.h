// Scoring the affordance heads on cached features, as the prior is used: contact PCK at 2/4/8
// cells of the 64×64 grid for the heatmap's arg-max (top-1) and for the nearest of the readout's K
// peaks (top-K: what a policy given K peaks can pick from), whether the peaks' strengths rank the
// right peak first, sub-goal position and geodesic rotation errors, the image-centre and
// nearest-object-centroid baselines on the same rows, and percentile-bootstrap intervals over
// episodes (rows of one episode are not independent draws).
#pragma once

#include <array>

#include <vector>

#include "learners/affordance/feature_rows.h"
#include "learners/affordance/heads.h"
#include "learners/affordance/injection.h"  // the readout's defaults

namespace g2p::affordance {

// One row's scores; distances in cells of the 64 grid.
struct RowScore {
  int64_t episode = 0;
  bool contact = false, subgoal = false;
  double top1 = 0, topk = 0, centre = 0;  // arg-max cell, nearest readout peak, image centre
  int nearest_rank = 0;                   // peaks stronger than the nearest one (0: it is the strongest)
  // The nearest-object-centroid baseline (NearestCentroidDistance); −1: the row has no centroids.
  double object = -1;
  double position_m = 0, rotation_deg = 0;
};

struct AffordanceMetrics {
  int64_t contacts = 0, subgoals = 0;
  int k = kReadoutPeaks;
  double pck2 = 0, pck4 = 0, pck8 = 0;  // fractions of contact rows, top-1
  double topk_pck2 = 0, topk_pck4 = 0, topk_pck8 = 0;
  double centre_pck2 = 0, centre_pck4 = 0, centre_pck8 = 0;
  int64_t object_rows = 0;  // contact rows with object centroids (the baseline's PCK is over these)
  double object_pck2 = 0, object_pck4 = 0, object_pck8 = 0;
  // Of the rows where a peak lies within 8 cells, the fraction where the nearest is the strongest.
  double strongest_is_nearest = 0;
  double position_error_m = 0, rotation_error_deg = 0;  // means over sub-goal rows
};

// The image-centre baseline's contact PCK in the pck fields (for printing it as a row); no sub-goal.
AffordanceMetrics CentreBaseline(const AffordanceMetrics& m);

// The nearest-object-centroid baseline of one contact at (u, v) ∈ [0, 1]²: the distance, in cells
// of the 64 grid, to the nearest centroid of the objects in view (centroids: objects × 3 as
// Demo::object_centroids — u, v, pixel count; count 0 = not in view); +∞ when none is. It knows
// where every object is and picks the right one, but not where on it the hand goes: what a prior
// that only finds objects can reach at best.
double NearestCentroidDistance(const float* centroids, int64_t objects, double u, double v);
// Its PCK in the pck fields (for printing it as a row), over the rows that have centroids.
AffordanceMetrics NearestObjectBaseline(const AffordanceMetrics& m);

// The mean sub-goal row (Δposition, 6-D rotation) of the valid rows among `train`; their count in *valid.
std::array<double, 9> MeanSubgoal(const Tensor& targets, const std::vector<int64_t>& train, int64_t* valid = nullptr);
// The constant sub-goal: the mean of the `train` rows' sub-goals (the 6-D rotation averaged, then
// orthonormalised by the distance), scored on `rows`. A head below it has learned more than the
// average displacement; one at it has learned the average only. No contact fields.
AffordanceMetrics MeanSubgoalBaseline(const Tensor& targets, const std::vector<int64_t>& train,
                                      const std::vector<int64_t>& rows);

// rows: indices into features [N, C, 16, 16] / targets [N, 16] (feature_cache.h columns).
std::vector<RowScore> ScoreRows(const AffordanceHeads& heads, const FeatureRows& features, const Tensor& targets,
                                const std::vector<int64_t>& rows, int k = kReadoutPeaks);
AffordanceMetrics Summarise(const std::vector<RowScore>& rows, int k = kReadoutPeaks);
AffordanceMetrics Evaluate(const AffordanceHeads& heads, const FeatureRows& features, const Tensor& targets,
                           const std::vector<int64_t>& rows, int k = kReadoutPeaks);

// 95 % percentile-bootstrap intervals of the summary, episodes resampled with replacement.
struct MetricsInterval {
  AffordanceMetrics lo, hi;
};
MetricsInterval BootstrapOverEpisodes(const std::vector<RowScore>& rows, int k, int resamples = 1000,
                                      uint64_t seed = 0);

// The rows' features and targets as a batch, the targets as the loss wants them.
HeadsTargets GatherTargets(const Tensor& targets, const std::vector<int64_t>& rows, double sigma_cells);

}  // namespace g2p::affordance
