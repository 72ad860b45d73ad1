// The one percentile bootstrap, and the correlation and slope it resamples, against direct
// computations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/random/bootstrap.h"
#include "core/random/rng.h"

namespace g2p {
namespace {

// Pearson's r written from its definition in long double, sums of products of deviations.
double DirectCorrelation(const std::vector<double>& a, const std::vector<double>& b) {
  long double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= a.size(), mb /= b.size();
  long double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i)
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  return static_cast<double>(sab / std::sqrt(saa * sbb));
}

TEST(Bootstrap, CorrelationAndSlopeMatchTheirDefinitions) {
  Rng rng(3);
  std::vector<double> a(40), b(40);
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = 0.5 + 0.03 * rng.Normal();  // metres about half a metre, as hand positions are
    b[i] = 0.4 + 0.7 * (a[i] - 0.5) + 0.01 * rng.Normal();
  }
  EXPECT_NEAR(*Correlation(a, b), DirectCorrelation(a, b), 1e-12);
  // The slope of b on a solves the normal equations: Σ (a − ā)(b − s·a − c) = 0.
  const double s = *Slope(a, b);
  double ma = 0, mb = 0, residual_dot = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / a.size(), mb += b[i] / b.size();
  for (size_t i = 0; i < a.size(); ++i) residual_dot += (a[i] - ma) * (b[i] - mb - s * (a[i] - ma));
  EXPECT_NEAR(residual_dot, 0.0, 1e-14);
  EXPECT_NEAR(s, 0.7, 0.1);
  // An exact line: r = 1, slope as drawn.
  std::vector<double> line(a.size());
  for (size_t i = 0; i < a.size(); ++i) line[i] = -2.0 * a[i] + 1.0;
  EXPECT_NEAR(*Correlation(a, line), -1.0, 1e-12);
  EXPECT_NEAR(*Slope(a, line), -2.0, 1e-9);
}

TEST(Bootstrap, ConstantSidesAndTooFewPairsAreUndefined) {
  const std::vector<double> a = {1, 2, 3}, flat = {0.25, 0.25, 0.25};
  EXPECT_FALSE(Correlation(a, flat).has_value());
  EXPECT_FALSE(Correlation(flat, a).has_value());
  EXPECT_FALSE(Slope(flat, a).has_value());
  EXPECT_TRUE(Slope(a, flat).has_value());  // a flat follower is a slope of 0, not undefined
  EXPECT_NEAR(*Slope(a, flat), 0.0, 1e-15);
  EXPECT_FALSE(Correlation(std::vector<double>{1}, std::vector<double>{2}).has_value());
  // Over a resample's rows: the pairs of those rows, repeats counted.
  const std::vector<int64_t> rows = {0, 0, 0};
  EXPECT_FALSE(Correlation(a, a, &rows).has_value());
}

TEST(Bootstrap, PercentilesAreTheSortedStatisticsOfTheDrawsInOrder) {
  const std::vector<double> x = {0, 1, 0, 1, 1, 0, 0, 1, 1, 1};
  const auto mean = [&](const std::vector<int64_t>& rows) -> std::optional<double> {
    double s = 0;
    for (const int64_t i : rows) s += x[i];
    return s / rows.size();
  };
  const Percentiles p = BootstrapPercentiles(10, mean, 400, 5);
  // Independently: the same stream, n draws a resample, sorted, the values at ⌊q·400⌋.
  Rng rng(5, 0xb007);
  std::vector<double> means;
  for (int r = 0; r < 400; ++r) {
    double s = 0;
    for (int i = 0; i < 10; ++i) s += x[rng.Integer(0, 10)];
    means.push_back(s / 10);
  }
  std::sort(means.begin(), means.end());
  EXPECT_EQ(p.used, 400);
  EXPECT_EQ(p.lo, means[10]);
  EXPECT_EQ(p.hi, means[390]);
  EXPECT_LE(p.lo, 0.6);
  EXPECT_GE(p.hi, 0.6);
  // Undefined resamples are left out; none defined gives used = 0.
  int calls = 0;
  const Percentiles half = BootstrapPercentiles(
      10,
      [&](const std::vector<int64_t>&) -> std::optional<double> {
        return ++calls % 2 ? std::optional(1.0) : std::nullopt;
      },
      100);
  EXPECT_EQ(half.used, 50);
  EXPECT_EQ(BootstrapPercentiles(
                10, [](const std::vector<int64_t>&) { return std::optional<double>(); }, 50)
                .used,
            0);
}

}  // namespace
}  // namespace g2p
