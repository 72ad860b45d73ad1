// How good extracted labels are, measured against a simulator's /truth (never used to make them).
#pragma once

#include <vector>

#include "core/data/gameplay/grasp_intervals.h"
#include "core/data/io/recording.h"

namespace g2p {

struct IntervalScores {
  int detected = 0, truth = 0, matched = 0;
  double recall() const { return truth ? static_cast<double>(matched) / truth : 0.0; }
  double precision() const { return detected ? static_cast<double>(matched) / detected : 0.0; }
};

// Temporal IoU of two inclusive frame intervals.
double TemporalIoU(uint32_t a0, uint32_t a1, uint32_t b0, uint32_t b1);

// One-to-one matching, same hand: a detected interval is a true grasp when its contact frame is
// within `max_onset_s` of the true one and the two overlap (greedy by onset gap). Onsets, not
// IoU: the labelling truncates intervals at 3 s by design, and true holds can last a minute.
IntervalScores ScoreIntervals(const Recording& r, const std::vector<GraspInterval>& detected, double max_onset_s = 0.5);

}  // namespace g2p
