// Grasp intervals from hand kinematics only (Sec. III-C, "Trajectory segmentation"): no game
// events, no proximity. Per hand: finger curl per tracked frame; thresholds at per-recording
// percentiles with hysteresis; the coarse closure onset refined to the local minimum of palm
// speed; intervals under 5 frames dropped, over 3 s truncated, with under 6 cm of pre-contact
// motion rejected; the sub-goal endpoint t_r^kp retracted from the end until the displacement is
// plausible and the camera is still (so locomotion is excluded). Untracked frames never start
// or extend an interval: a dropout ends it at the last tracked frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/data/io/recording.h"

namespace g2p {

struct GraspConfig {  // every threshold named, the paper's defaults
  // kPercentile (the paper's literal rule): thresholds at the 35th/55th percentiles of the
  // recording's curl. kBimodal (the default): the same fractions of the way from the open-hand
  // mode to the closed-hand mode of an Otsu split. The percentile rule presumes hands closed in
  // about half the frames; in gameplay they hold something in 13–42% of frames, the 55th
  // percentile lands inside the open mode and the detector chatters on tracking noise
  // (measured, docs/labels.md: interval precision 0.17 against 1.00).
  enum class Thresholds { kPercentile, kBimodal } thresholds = Thresholds::kBimodal;
  double low_percentile = 35.0, high_percentile = 55.0;  // curl thresholds, per recording and hand
  int min_frames = 5;                                    // shorter closures are jitter
  double max_seconds = 3.0;                              // longer intervals are truncated
  double min_precontact_m = 0.06;                        // palm displacement over the lookback before t_c
  double lookback_s = 1.5;                               // H_r of Eq. 1
  // The onset moves to the palm-speed minimum within [onset − before, onset + after]: the hand
  // comes to rest on the object just after the fingers start closing; searching only backward
  // finds the stop at a pre-grasp via point instead (measured on the replica).
  double onset_search_before_s = 0.15, onset_search_after_s = 0.5;
  double kp_max_displacement_m = 0.6;  // a plausible sub-goal displacement from the contact
  double kp_max_camera_speed = 0.25;   // m/s: above this the player is walking
  // A closure the game saw grasp nothing is not a grasp: an idle hand curls while the other works.
  // Kept only when the game logged a grasp by this hand within [onset − slack, end] (recordings
  // without /events, as from other sources, skip the rule).
  bool require_game_grasp = true;
  double game_grasp_slack_s = 0.5;
};

struct GraspInterval {
  int hand = 0;
  uint32_t t_c = 0, t_r = 0, t_r_kp = 0;
  bool truncated = false, cut_by_dropout = false;
};

struct GraspRuleCounts {  // what happened to every candidate closure, per rule
  int candidates = 0, too_short = 0, truncated = 0, low_motion = 0, no_keypoint = 0, cut_by_dropout = 0, kept = 0;
  int no_game_grasp = 0;   // the game logged no grasp by that hand during the closure
  int resumed_closed = 0;  // the hand came back from a dropout already closed: no onset seen, not a grasp
  double low_threshold[2] = {0, 0}, high_threshold[2] = {0, 0};
};

std::vector<GraspInterval> DetectGraspIntervals(const Recording& r, const GraspConfig& c,
                                                GraspRuleCounts* counts = nullptr);

// The p-th percentile with linear interpolation between closest ranks (NumPy's default).
double Percentile(std::vector<double> values, double p);
// Otsu's split of values into two modes: returns (mean below, mean above) the split.
std::pair<double, double> BimodalMeans(const std::vector<double>& values);

}  // namespace g2p
