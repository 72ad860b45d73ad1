// Affordance metrics.
#include "learners/affordance/evaluate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "core/geometry/rotation6d.h"
#include "core/random/rng.h"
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

double NearestCentroidDistance(const float* centroids, int64_t objects, double u, double v) {
  double best = std::numeric_limits<double>::infinity();
  for (int64_t i = 0; i < objects; ++i) {
    const float* c = centroids + 3 * i;
    if (c[2] > 0) best = std::min(best, 64 * std::hypot(c[0] - u, c[1] - v));
  }
  return best;
}

AffordanceMetrics NearestObjectBaseline(const AffordanceMetrics& m) {
  AffordanceMetrics c;
  c.contacts = c.object_rows = m.object_rows;
  c.pck2 = c.object_pck2 = m.object_pck2;
  c.pck4 = c.object_pck4 = m.object_pck4;
  c.pck8 = c.object_pck8 = m.object_pck8;
  return c;
}

namespace {

// A predicted sub-goal p (9) against a target row's: position error (metres) and the geodesic
// angle between the two 6-D rotations (degrees).
double PositionError(const double* p, const float* r) {
  return std::hypot(p[0] - r[kSubgoal], p[1] - r[kSubgoal + 1], p[2] - r[kSubgoal + 2]);
}
double RotationErrorDeg(const double* p, const float* r) {
  Tensor a = Tensor::Empty({1, 6}), b = Tensor::Empty({1, 6});
  std::copy(p + 3, p + 9, a.data());
  std::copy(r + kSubgoal + 3, r + kSubgoal + 9, b.data());
  return GeodesicDistance6d(Var(a), Var(b), 0.0).value().data()[0] * 180.0 / M_PI;
}

}  // namespace

std::array<double, 9> MeanSubgoal(const Tensor& targets, const std::vector<int64_t>& train, int64_t* valid) {
  std::array<double, 9> mean{};
  int64_t n = 0;
  for (int64_t i : train) {
    const float* r = targets.data() + i * kTargetColumns;
    if (r[kSubgoalValid] <= 0) continue;
    for (int j = 0; j < 9; ++j) mean[j] += r[kSubgoal + j];
    ++n;
  }
  if (n > 0)
    for (double& v : mean) v /= n;
  if (valid) *valid = n;
  return mean;
}

AffordanceMetrics MeanSubgoalBaseline(const Tensor& targets, const std::vector<int64_t>& train,
                                      const std::vector<int64_t>& rows) {
  int64_t n = 0;
  const std::array<double, 9> mean = MeanSubgoal(targets, train, &n);
  AffordanceMetrics m;
  if (n == 0) return m;
  for (int64_t i : rows) {
    const float* r = targets.data() + i * kTargetColumns;
    if (r[kSubgoalValid] <= 0) continue;
    m.position_error_m += PositionError(mean.data(), r);
    m.rotation_error_deg += RotationErrorDeg(mean.data(), r);
    ++m.subgoals;
  }
  if (m.subgoals) m.position_error_m /= m.subgoals, m.rotation_error_deg /= m.subgoals;
  return m;
}

std::vector<RowScore> ScoreRows(const AffordanceHeads& heads, const FeatureRows& features, const Tensor& targets,
                                const std::vector<int64_t>& rows, int k) {
  std::vector<RowScore> scores;
  scores.reserve(rows.size());
  NoGradGuard no_grad;
  constexpr size_t kBatch = 128;
  for (size_t at = 0; at < rows.size(); at += kBatch) {
    const std::vector<int64_t> batch(rows.begin() + at, rows.begin() + std::min(rows.size(), at + kBatch));
    const HeadsOutput out = heads(Var(features.Gather(batch)));
    const Tensor& hm = out.heatmap.value();
    const Tensor peaks = TopKReadout(out.heatmap, k, kReadoutWindow, kReadoutNms).value();  // [n, k, 3]: u, v, s
    for (size_t i = 0; i < batch.size(); ++i) {
      const float* r = targets.data() + batch[i] * kTargetColumns;
      RowScore s;
      s.episode = static_cast<int64_t>(r[kEpisode]);
      if (r[kContactValid] > 0) {
        s.contact = true;
        const float* logits = hm.data() + i * 64 * 64;
        const int best = static_cast<int>(std::max_element(logits, logits + 64 * 64) - logits);
        const double gu = r[kU] * 64, gv = r[kV] * 64;
        s.top1 = std::hypot(best % 64 + 0.5 - gu, best / 64 + 0.5 - gv);
        s.centre = std::hypot(32 - gu, 32 - gv);
        const float* p = peaks.data() + i * k * 3;
        int nearest = 0;
        s.topk = 1e9;
        for (int j = 0; j < k; ++j) {
          const double d = std::hypot(p[3 * j] * 64 - gu, p[3 * j + 1] * 64 - gv);
          if (d < s.topk) s.topk = d, nearest = j;
        }
        for (int j = 0; j < k; ++j) s.nearest_rank += p[3 * j + 2] > p[3 * nearest + 2];
      }
      if (r[kSubgoalValid] > 0) {
        s.subgoal = true;
        const float* q = out.subgoal.value().data() + 9 * i;
        const double p[9] = {q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8]};
        s.position_m = PositionError(p, r);
        s.rotation_deg = RotationErrorDeg(p, r);
      }
      scores.push_back(s);
    }
  }
  return scores;
}

AffordanceMetrics Summarise(const std::vector<RowScore>& rows, int k) {
  AffordanceMetrics m;
  m.k = k;
  int64_t found = 0;
  for (const RowScore& s : rows) {
    if (s.contact) {
      ++m.contacts;
      m.pck2 += s.top1 <= 2, m.pck4 += s.top1 <= 4, m.pck8 += s.top1 <= 8;
      m.topk_pck2 += s.topk <= 2, m.topk_pck4 += s.topk <= 4, m.topk_pck8 += s.topk <= 8;
      m.centre_pck2 += s.centre <= 2, m.centre_pck4 += s.centre <= 4, m.centre_pck8 += s.centre <= 8;
      if (s.topk <= 8) ++found, m.strongest_is_nearest += s.nearest_rank == 0;
      if (s.object >= 0)
        ++m.object_rows, m.object_pck2 += s.object <= 2, m.object_pck4 += s.object <= 4, m.object_pck8 += s.object <= 8;
    }
    if (s.subgoal) ++m.subgoals, m.position_error_m += s.position_m, m.rotation_error_deg += s.rotation_deg;
  }
  if (m.contacts) {
    for (double* v : {&m.pck2, &m.pck4, &m.pck8, &m.topk_pck2, &m.topk_pck4, &m.topk_pck8, &m.centre_pck2,
                      &m.centre_pck4, &m.centre_pck8})
      *v /= m.contacts;
  }
  if (m.object_rows)
    for (double* v : {&m.object_pck2, &m.object_pck4, &m.object_pck8}) *v /= m.object_rows;
  if (found) m.strongest_is_nearest /= found;
  if (m.subgoals) m.position_error_m /= m.subgoals, m.rotation_error_deg /= m.subgoals;
  return m;
}

AffordanceMetrics Evaluate(const AffordanceHeads& heads, const FeatureRows& features, const Tensor& targets,
                           const std::vector<int64_t>& rows, int k) {
  return Summarise(ScoreRows(heads, features, targets, rows, k), k);
}

MetricsInterval BootstrapOverEpisodes(const std::vector<RowScore>& rows, int k, int resamples, uint64_t seed) {
  std::map<int64_t, std::vector<size_t>> by_episode;
  for (size_t i = 0; i < rows.size(); ++i) by_episode[rows[i].episode].push_back(i);
  std::vector<const std::vector<size_t>*> episodes;
  for (const auto& [id, members] : by_episode) episodes.push_back(&members);
  std::vector<AffordanceMetrics> draws;
  Rng rng(seed, 0xb007);
  for (int b = 0; b < resamples && !episodes.empty(); ++b) {
    std::vector<RowScore> sample;
    for (size_t e = 0; e < episodes.size(); ++e)
      for (size_t i : *episodes[static_cast<size_t>(rng.Uniform() * episodes.size())]) sample.push_back(rows[i]);
    draws.push_back(Summarise(sample, k));
  }
  MetricsInterval out;
  out.lo.k = out.hi.k = k;
  if (draws.empty()) return out;
  // Each field's 2.5th and 97.5th percentiles, one field at a time.
  auto field = [&](double AffordanceMetrics::*f) {
    std::vector<double> v;
    for (const AffordanceMetrics& d : draws) v.push_back(d.*f);
    std::sort(v.begin(), v.end());
    out.lo.*f = v[static_cast<size_t>(0.025 * (v.size() - 1))];
    out.hi.*f = v[static_cast<size_t>(0.975 * (v.size() - 1))];
  };
  for (auto f :
       {&AffordanceMetrics::pck2, &AffordanceMetrics::pck4, &AffordanceMetrics::pck8, &AffordanceMetrics::topk_pck2,
        &AffordanceMetrics::topk_pck4, &AffordanceMetrics::topk_pck8, &AffordanceMetrics::centre_pck2,
        &AffordanceMetrics::centre_pck4, &AffordanceMetrics::centre_pck8, &AffordanceMetrics::object_pck2,
        &AffordanceMetrics::object_pck4, &AffordanceMetrics::object_pck8, &AffordanceMetrics::strongest_is_nearest,
        &AffordanceMetrics::position_error_m, &AffordanceMetrics::rotation_error_deg})
    field(f);
  return out;
}

}  // namespace g2p::affordance
