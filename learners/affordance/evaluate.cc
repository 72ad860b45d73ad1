// Affordance metrics.
#include "learners/affordance/evaluate.h"

#include <cmath>

#include "core/geometry/rotation6d.h"
#include "learners/affordance/feature_cache.h"

namespace g2p::affordance {

HeadsTargets GatherTargets(const Tensor& targets, const std::vector<int64_t>& rows, double sigma_cells) {
  const int64_t n = static_cast<int64_t>(rows.size());
  HeadsTargets t;
  t.heatmap = Tensor::Zeros({n, 64, 64});
  t.uv = Tensor::Zeros({n, 2});
  t.contact_valid = Tensor::Zeros({n});
  t.subgoal = Tensor::Zeros({n, 9});
  t.subgoal_valid = Tensor::Zeros({n});
  for (int64_t i = 0; i < n; ++i) {
    const float* r = targets.data() + rows[i] * kTargetColumns;
    if (r[kContactValid] > 0) {
      const Tensor g = GaussianTarget(r[kU], r[kV], 64, sigma_cells);
      std::copy(g.data(), g.data() + 64 * 64, t.heatmap.data() + i * 64 * 64);
      t.uv.data()[2 * i] = r[kU];
      t.uv.data()[2 * i + 1] = r[kV];
      t.contact_valid.data()[i] = 1;
    }
    std::copy(r + kSubgoal, r + kSubgoal + 9, t.subgoal.data() + 9 * i);
    t.subgoal_valid.data()[i] = r[kSubgoalValid];
  }
  return t;
}

AffordanceMetrics CentreBaseline(const AffordanceMetrics& m) {
  AffordanceMetrics c;
  c.contacts = m.contacts;
  c.pck2 = c.centre_pck2 = m.centre_pck2;
  c.pck4 = c.centre_pck4 = m.centre_pck4;
  c.pck8 = c.centre_pck8 = m.centre_pck8;
  return c;
}

AffordanceMetrics Evaluate(const AffordanceHeads& heads, const Tensor& features, const Tensor& targets,
                           const std::vector<int64_t>& rows) {
  AffordanceMetrics m;
  NoGradGuard no_grad;
  constexpr size_t kBatch = 128;
  for (size_t at = 0; at < rows.size(); at += kBatch) {
    const std::vector<int64_t> batch(rows.begin() + at, rows.begin() + std::min(rows.size(), at + kBatch));
    const HeadsOutput out = heads(Var(GatherRows(features, batch)));
    const Tensor& hm = out.heatmap.value();
    // Rotation error needs both 6-D vectors; compute per row below from the predicted columns.
    std::vector<int64_t> sub_rows;
    for (size_t i = 0; i < batch.size(); ++i) {
      const float* r = targets.data() + batch[i] * kTargetColumns;
      if (r[kContactValid] > 0) {
        const float* logits = hm.data() + i * 64 * 64;
        int best = 0;
        for (int c = 1; c < 64 * 64; ++c)
          if (logits[c] > logits[best]) best = c;
        const double gu = r[kU] * 64, gv = r[kV] * 64;
        const double d = std::hypot(best % 64 + 0.5 - gu, best / 64 + 0.5 - gv), dc = std::hypot(32 - gu, 32 - gv);
        ++m.contacts;
        m.pck2 += d <= 2, m.pck4 += d <= 4, m.pck8 += d <= 8;
        m.centre_pck2 += dc <= 2, m.centre_pck4 += dc <= 4, m.centre_pck8 += dc <= 8;
      }
      if (r[kSubgoalValid] > 0) {
        const float* p = out.subgoal.value().data() + 9 * i;
        m.position_error_m += std::hypot(p[0] - r[kSubgoal], p[1] - r[kSubgoal + 1], p[2] - r[kSubgoal + 2]);
        Tensor a = Tensor::Empty({1, 6}), b = Tensor::Empty({1, 6});
        std::copy(p + 3, p + 9, a.data());
        std::copy(r + kSubgoal + 3, r + kSubgoal + 9, b.data());
        m.rotation_error_deg += GeodesicDistance6d(Var(a), Var(b), 0.0).value().data()[0] * 180.0 / M_PI;
        ++m.subgoals;
      }
    }
  }
  if (m.contacts) {
    for (double* v : {&m.pck2, &m.pck4, &m.pck8, &m.centre_pck2, &m.centre_pck4, &m.centre_pck8}) *v /= m.contacts;
  }
  if (m.subgoals) m.position_error_m /= m.subgoals, m.rotation_error_deg /= m.subgoals;
  return m;
}

}  // namespace g2p::affordance
