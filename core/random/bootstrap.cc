#include "core/random/bootstrap.h"

#include <algorithm>
#include <cmath>

#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p {
namespace {

// Centred second moments of the pairs (every pair, or a resample's rows), in two passes so that
// a spread of millimetres about positions of metres keeps its digits.
struct Moments {
  double n = 0, var_a = 0, var_b = 0, cov = 0;
};

Moments MomentsOf(const std::vector<double>& a, const std::vector<double>& b, const std::vector<int64_t>* rows) {
  G2P_CHECK(a.size() == b.size(), a.size(), b.size());
  const auto each = [&](const auto& f) {
    if (rows)
      for (const int64_t i : *rows) f(a[i], b[i]);
    else
      for (size_t i = 0; i < a.size(); ++i) f(a[i], b[i]);
  };
  Moments m;
  double mean_a = 0, mean_b = 0;
  each([&](double x, double y) { m.n += 1, mean_a += x, mean_b += y; });
  if (m.n == 0) return m;
  mean_a /= m.n, mean_b /= m.n;
  each([&](double x, double y) {
    m.var_a += (x - mean_a) * (x - mean_a), m.var_b += (y - mean_b) * (y - mean_b),
        m.cov += (x - mean_a) * (y - mean_b);
  });
  m.var_a /= m.n, m.var_b /= m.n, m.cov /= m.n;
  return m;
}

// Constant: a standard deviation under 1e-9 (of metres, degrees: below anything measured).
bool Constant(double var) {
  return !(var > 1e-18);
}

}  // namespace

Percentiles BootstrapPercentiles(
    int64_t n, const std::function<std::optional<double>(const std::vector<int64_t>& rows)>& statistic, int resamples,
    uint64_t seed) {
  G2P_CHECK(n > 0 && resamples > 0, n, resamples);
  Rng rng(seed, 0xb007);
  std::vector<double> values;
  values.reserve(resamples);
  std::vector<int64_t> rows(n);
  for (int r = 0; r < resamples; ++r) {
    for (int64_t& i : rows) i = rng.Integer(0, n);
    if (const std::optional<double> v = statistic(rows)) values.push_back(*v);
  }
  Percentiles p;
  p.used = static_cast<int>(values.size());
  if (values.empty()) return p;
  std::sort(values.begin(), values.end());
  const auto at = [&](double q) {
    return values[std::min(values.size() - 1, static_cast<size_t>(q * values.size()))];
  };
  p.lo = at(0.025), p.hi = at(0.975);
  return p;
}

std::optional<double> Correlation(const std::vector<double>& a, const std::vector<double>& b,
                                  const std::vector<int64_t>* rows) {
  const Moments m = MomentsOf(a, b, rows);
  if (m.n < 2 || Constant(m.var_a) || Constant(m.var_b)) return std::nullopt;
  return std::clamp(m.cov / std::sqrt(m.var_a * m.var_b), -1.0, 1.0);
}

std::optional<double> Slope(const std::vector<double>& a, const std::vector<double>& b) {
  const Moments m = MomentsOf(a, b, nullptr);
  if (m.n < 2 || Constant(m.var_a)) return std::nullopt;
  return m.cov / m.var_a;
}

}  // namespace g2p
