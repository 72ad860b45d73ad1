// Affordance labels from grasp intervals (Sec. III-C): contact points by Eq. 1 and sub-goals by
// Eq. 2, and the g2p.labels/1 file (docs/formats.md) that holds them.
//
// Eq. 1: u_t = π(K, T_wc,t · p_τ(t)), τ(t) = t_c on [t_c − H_r, t_c] and t after t_c; each frame
// uses its own camera; z ≤ 0 or outside the image ⇒ masked (and frames after t_c whose hand is
// untracked, whose palm is unknown). Eq. 2: δ = [R_tcᵀ(p_kp − p_tc), ρ(R_tcᵀ R_kp)] with ρ the
// first two columns stacked. With `refine` (g2p's default), the palm poses at t_c and t_r^kp are
// refined with Ceres (palm_refinement.h) and p_tc of Eq. 1 is the refined position; without, they
// are the tracked palm joint's.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/data/gameplay/grasp_intervals.h"
#include "core/data/io/recording.h"

namespace g2p {

inline constexpr const char* kLabelsSchema = "g2p.labels/1";

struct GraspLabel {
  uint32_t recording = 0;
  uint8_t hand = 0;
  uint32_t t_c = 0, t_r = 0, t_r_kp = 0;
  int32_t object = -1;
  std::array<double, 7> palm_c{}, palm_kp{};  // position + quaternion wxyz
  std::array<float, 9> subgoal{};
};

struct FrameLabel {
  uint32_t recording = 0, frame = 0, grasp = 0;
  float u = 0, v = 0;  // pixels
  uint8_t valid = 0;
};

// Which recording a labels file was extracted from, beyond its name: a recording of another
// session (or a shorter one) under the same name must not be rendered with these labels.
struct RecordingIdentity {
  std::string content;  // FileContentHash of the file
  int64_t frames = 0;
  int64_t seed = 0;
};

struct Labels {
  double H_r_s = 1.5;
  int heatmap = 64;
  int64_t image_width = 0, image_height = 0;
  std::vector<std::string> recordings;
  std::vector<RecordingIdentity> sources;  // per recording; empty in files of g2p before it was recorded
  std::vector<GraspLabel> grasps;
  std::vector<FrameLabel> frames;
};

// Appends the labels of one recording (index `rec` in labels.recordings).
void AppendLabels(const Recording& r, uint32_t rec, const std::vector<GraspInterval>& intervals, Labels& labels,
                  bool refine = false);

// Appends the grasps and frames of `part` — labels of recordings already numbered as in `into`,
// made apart (one per worker) — after those of `into`, the frames' grasp indices moved past
// into's grasps. The camera sizes must agree; recordings and sources are the caller's to add.
void MergeLabels(Labels&& part, Labels& into);

// Sub-goal error against /truth (the true palm poses at the same t_c and t_r^kp): mean position
// error (m) and geodesic rotation error (rad), for the labels' poses and for the raw palm joint.
struct SubgoalErrors {
  int grasps = 0;
  double position = 0, rotation = 0, raw_position = 0, raw_rotation = 0;
};
SubgoalErrors ScoreSubgoals(const Recording& r, uint32_t rec, const Labels& labels);

// δ of Eq. 2 from two palm poses (position + quaternion wxyz).
std::array<float, 9> Subgoal(const std::array<double, 7>& contact, const std::array<double, 7>& keypoint);

void WriteLabels(const std::string& path, const Labels& labels);  // atomic
Labels ReadLabels(const std::string& path);                       // refuses a malformed file, naming file and dataset

// Contact PCK@px on the heatmap grid of lookback labels against the true palm at the true
// contact frame (same frame's camera), for grasps matched to /truth by IoU ≥ 0.5.
struct ContactScores {
  int labels = 0, hits = 0;
  double pck() const { return labels ? static_cast<double>(hits) / labels : 0.0; }
};
ContactScores ScoreContacts(const Recording& r, uint32_t rec, const Labels& labels, double grid_px = 2.0);

}  // namespace g2p
