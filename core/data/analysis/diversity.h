// Table V (b), behavioural diversity, as docs/protocol.md defines it, on gameplay and on robot demos
// alike: approach spread, unimodal groups (BIC), occupancy entropy, contact-chain length.
//
// Choices the definitions leave open, made once here for both kinds of data:
// - an approach is the unit vector from where the hand (end effector) last was 10 cm from the
//   contact point to the contact point, rotated into the grasped object's frame at contact;
// - task groups: gameplay groups by the grasped object's kind, demos by their task;
// - occupancy: hand positions in a heading-aligned frame at the head (so walking through the
//   kitchen does not count as workspace) or end-effector positions in the robot's frame, over
//   an 8×8×8 grid spanning the data's own 1st–99th percentiles per axis; normalised by ln 512;
// - contact chain: grasps between resets (a new recipe resets the kitchen; a demo is an episode).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/io/demos.h"
#include "core/data/io/recording.h"

namespace g2p::analysis {

struct DiversityInput {
  std::map<std::string, std::vector<Eigen::Vector3d>> approaches;  // group → unit directions
  std::vector<Eigen::Vector3d> positions;                          // workspace samples
  std::vector<int> grasps_per_episode;
  void Add(const DiversityInput& o);
};

struct Diversity {
  double approach_spread = 0;  // mean over groups of 1 − ‖mean unit direction‖
  int groups = 0, unimodal_groups = 0;
  int small_groups = 0;  // groups with too few approaches for BIC (not counted in `groups`)
  double occupancy_entropy = 0;
  double chain_length = 0;
};

inline constexpr int kMinApproachesPerGroup = 8;
inline constexpr double kApproachLengthM = 0.10;

Diversity MeasureDiversity(const DiversityInput& in);

// 1 − ‖mean‖ of unit vectors (0: all alike, → 1: spread over the sphere).
double ApproachSpread(const std::vector<Eigen::Vector3d>& directions);
// Normalised Shannon entropy of the points over a bins³ grid over their 1st–99th percentiles.
double OccupancyEntropy(const std::vector<Eigen::Vector3d>& points, int bins = 8);
// The unit approach over the last `length` metres of path[0..contact], or nothing if the path
// never got that far from the contact point (invalid samples are skipped).
bool ApproachDirection(const std::vector<Eigen::Vector3d>& path, const std::vector<bool>& valid, int64_t contact,
                       double length, Eigen::Vector3d* direction);

// Gameplay: the kept grasps of `labels` for recording `rec` (object from the labels, else the
// object nearest the palm at contact), tracked palm positions, resets where a new recipe starts.
DiversityInput GameplayDiversity(const Recording& r, uint32_t rec, const Labels& labels);
// Robot demos: grasps from affordance/ (object_pose gives the frame), ee_pos, one episode per demo.
DiversityInput DemosDiversity(const DemosFile& f, const std::string& group);

}  // namespace g2p::analysis
