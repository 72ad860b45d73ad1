// How good extracted labels are, measured against a simulator's /truth (never used to make them).
#pragma once

#include <vector>

#include "core/gameplay/grasp_intervals.h"
#include "core/io/recording.h"

namespace g2p {

struct IntervalScores {
  int detected = 0, truth = 0, matched = 0;
  double recall() const { return truth ? static_cast<double>(matched) / truth : 0.0; }
  double precision() const { return detected ? static_cast<double>(matched) / detected : 0.0; }
};

// Temporal IoU of two inclusive frame intervals.
double TemporalIoU(uint32_t a0, uint32_t a1, uint32_t b0, uint32_t b1);

// One-to-one matching, same hand, temporal IoU of [t_c, t_r] ≥ min_iou, greedy by IoU.
IntervalScores ScoreIntervals(const Recording& r, const std::vector<GraspInterval>& detected, double min_iou = 0.5);

}  // namespace g2p
