// Label quality against simulator truth.
#include "core/data/gameplay/label_quality.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace g2p {

double TemporalIoU(uint32_t a0, uint32_t a1, uint32_t b0, uint32_t b1) {
  const double inter = std::max<double>(0, std::min<double>(a1, b1) - std::max<double>(a0, b0) + 1);
  return inter / (std::max<double>(a1, b1) - std::min<double>(a0, b0) + 1);
}

IntervalScores ScoreIntervals(const Recording& r, const std::vector<GraspInterval>& detected, double max_onset_s) {
  IntervalScores s;
  s.detected = static_cast<int>(detected.size());
  s.truth = static_cast<int>(r.true_contacts.size());
  const double max_gap = max_onset_s * r.fps;
  std::vector<std::tuple<double, int, int>> pairs;  // (onset gap, detected, truth)
  for (size_t i = 0; i < detected.size(); ++i)
    for (size_t j = 0; j < r.true_contacts.size(); ++j) {
      const GraspInterval& d = detected[i];
      const TrueContact& t = r.true_contacts[j];
      const double gap = std::abs(static_cast<double>(d.t_c) - t.t_contact);
      if (d.hand == t.hand && gap <= max_gap && TemporalIoU(d.t_c, d.t_r, t.t_contact, t.t_release) > 0)
        pairs.emplace_back(gap, static_cast<int>(i), static_cast<int>(j));
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> used_d(detected.size()), used_t(r.true_contacts.size());
  for (const auto& [gap, i, j] : pairs)
    if (!used_d[i] && !used_t[j]) {
      used_d[i] = used_t[j] = true;
      ++s.matched;
    }
  return s;
}

}  // namespace g2p
