// Label quality against simulator truth.
#include "core/gameplay/label_quality.h"

#include <algorithm>
#include <tuple>

namespace g2p {

double TemporalIoU(uint32_t a0, uint32_t a1, uint32_t b0, uint32_t b1) {
  const double inter = std::max<double>(0, std::min<double>(a1, b1) - std::max<double>(a0, b0) + 1);
  return inter / (std::max<double>(a1, b1) - std::min<double>(a0, b0) + 1);
}

IntervalScores ScoreIntervals(const Recording& r, const std::vector<GraspInterval>& detected, double min_iou) {
  IntervalScores s;
  s.detected = static_cast<int>(detected.size());
  s.truth = static_cast<int>(r.true_contacts.size());
  std::vector<std::tuple<double, int, int>> pairs;  // (iou, detected, truth)
  for (size_t i = 0; i < detected.size(); ++i)
    for (size_t j = 0; j < r.true_contacts.size(); ++j) {
      const GraspInterval& d = detected[i];
      const TrueContact& t = r.true_contacts[j];
      if (d.hand != t.hand) continue;
      const double iou = TemporalIoU(d.t_c, d.t_r, t.t_contact, t.t_release);
      if (iou >= min_iou) pairs.emplace_back(iou, static_cast<int>(i), static_cast<int>(j));
    }
  std::sort(pairs.rbegin(), pairs.rend());
  std::vector<bool> used_d(detected.size()), used_t(r.true_contacts.size());
  for (const auto& [iou, i, j] : pairs)
    if (!used_d[i] && !used_t[j]) {
      used_d[i] = used_t[j] = true;
      ++s.matched;
    }
  return s;
}

}  // namespace g2p
