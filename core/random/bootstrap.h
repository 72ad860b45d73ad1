// The percentile bootstrap, written once: every interval the reports print (paired differences of
// success, correlations of where a hand closes) resamples the same way, from the same stream.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace g2p {

struct Percentiles {
  double lo = 0, hi = 0;
  int used = 0;  // resamples whose statistic was defined
};

// Draws `resamples` samples of n indices with replacement (Rng(seed, 0xb007), n draws each, in
// order) and returns the statistic's 2.5 % and 97.5 % points over the draws where it is defined
// (the sorted values at ⌊q·used⌋). A statistic returns nullopt where a resample cannot define it
// (a correlation over a resample whose values are all equal). `used` 0: lo = hi = 0.
Percentiles BootstrapPercentiles(
    int64_t n, const std::function<std::optional<double>(const std::vector<int64_t>& rows)>& statistic,
    int resamples = 2000, uint64_t seed = 0);

// Pearson's r of (a, b), nullopt when either side is constant (or fewer than 2 pairs); over `rows`
// of them when given (a resample's indices).
std::optional<double> Correlation(const std::vector<double>& a, const std::vector<double>& b,
                                  const std::vector<int64_t>* rows = nullptr);

// The least-squares slope of b on a (b ≈ slope·a + c), nullopt when a is constant.
std::optional<double> Slope(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace g2p
