// Label quality against simulator truth.
#include "core/gameplay/label_quality.h"

#include <algorithm>
#include <tuple>

namespace g2p {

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
      const double inter =
          std::max<double>(0, std::min<double>(d.t_r, t.t_release) - std::max<double>(d.t_c, t.t_contact) + 1);
      const double uni = std::max<double>(d.t_r, t.t_release) - std::min<double>(d.t_c, t.t_contact) + 1;
      if (inter / uni >= min_iou) pairs.emplace_back(inter / uni, static_cast<int>(i), static_cast<int>(j));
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
