// Do a backbone's frozen features tell an object's yaw, or where it stands? A linear probe on a
// demos feature cache (`g2p features --demos`): ridge regression of the object's yaw (as
// (cos kθ, sin kθ), k the grip's symmetry) or place (x, y) from each frame's features,
// cross-validated by demo (no demo on both sides; the ridge strength chosen by inner folds of
// the training demos), for each pooling a learner may see — the channel means, the 4×4 and 8×8
// average-pooled grids, the full map — beside the constant that knows no image (the training
// folds' mean). The error is an angle folded by the symmetry (degrees) or a distance (mm).
//
// Before a grasp the hand has already turned to the object's yaw and the camera sees the hand, so
// by default each demo gives one frame, its earliest cached one, which must show the hand turned
// by under 2° (cache from the demos' start: `g2p features --demos --lookback 200`).
// scripts/feature_probe.py, written apart from it, is its oracle in the suite.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace g2p::affordance {

struct ProbeOptions {
  std::string target = "yaw";  // yaw | position
  int symmetry = 2;            // yaw: a box under a parallel grip is the same after a half turn
  int folds = 5;
  int object = -1;           // the object's index in `states`; −1: the one nearest the hand at most first closes
  bool first_frames = true;  // one frame a demo (its earliest cached), or every cached frame
};

struct ProbeLine {
  std::string pooling;  // mean, grid 4x4, grid 8x8, full 16x16, constant
  int64_t dims = 0;
  double median = 0;    // degrees or mm
  double under_10 = 0;  // fraction of frames within 10° or 10 mm
};

struct ProbeResult {
  std::string backbone;
  int object = 0;
  int64_t frames = 0, demos = 0;
  std::vector<ProbeLine> lines;
};

// Fails naming the cache or the demos file: a cache not made from demos, an episode the file does
// not hold, fewer demos than folds, a first frame with the hand already turned.
ProbeResult ProbeFeatures(const std::string& cache_dir, const std::string& demos_path, const ProbeOptions& o);

// The result as lines for a terminal ("  grid 4x4   640 dims: position error median 6.6 mm, …").
std::string ProbeText(const ProbeResult& r, const ProbeOptions& o, const std::string& cache_dir);

}  // namespace g2p::affordance
