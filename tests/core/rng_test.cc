// The seeded RNG: streams depend on (seed, stream) only, never on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/parallel/parallel.h"
#include "core/random/rng.h"

namespace g2p {
namespace {

TEST(Rng, SameSeedAndStreamSameValues) {
  Rng a(42, 3), b(42, 3), c(42, 4), d(43, 3);
  const double x = a.Uniform();
  EXPECT_EQ(x, b.Uniform());
  EXPECT_NE(x, c.Uniform());
  EXPECT_NE(x, d.Uniform());
}

TEST(Rng, FillIsIndependentOfThreadCount) {
  Tensor one = Tensor::Empty({300000}), two = Tensor::Empty({300000});
  {
    ThreadLimit limit(1);
    Rng r(7);
    r.FillNormal(one, 0, 1);
  }
  {
    ThreadLimit limit(2);
    Rng r(7);
    r.FillNormal(two, 0, 1);
  }
  EXPECT_EQ(one.ToVector(), two.ToVector());
}

TEST(Rng, FillEqualsSequentialDraws) {
  Tensor t = Tensor::Empty({5});
  Rng a(9), b(9);
  a.FillUniform(t, 0, 1);
  for (int i = 0; i < 5; ++i) EXPECT_FLOAT_EQ(t.data()[i], static_cast<float>(b.Uniform()));
}

TEST(Rng, NormalMomentsAndUniformRange) {
  Rng r(1);
  double s = 0, s2 = 0, lo = 1, hi = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = r.Normal();
    s += z;
    s2 += z * z;
    const double u = r.Uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.02);
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
}

TEST(Rng, IntegerAndPermutation) {
  Rng r(2);
  std::vector<int> counts(3, 0);
  for (int i = 0; i < 30000; ++i) ++counts[r.Integer(0, 3)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
  auto p = r.Permutation(50);
  std::sort(p.begin(), p.end());
  for (int i = 0; i < 50; ++i) EXPECT_EQ(p[i], i);
}

TEST(Rng, KeepFlagsHaveTheirRateAndIgnoreTheThreadCount) {
  const int64_t n = 400001;  // odd: the last pair has one element
  std::vector<uint8_t> one(n, 7), two(n, 7);
  Rng a(11), b(11);
  {
    ThreadLimit limit(1);
    a.FillKeep(one.data(), n, 0.3);
  }
  {
    ThreadLimit limit(2);
    b.FillKeep(two.data(), n, 0.3);
  }
  EXPECT_EQ(one, two);
  EXPECT_EQ(a.counter(), static_cast<uint64_t>((n + 1) / 2));  // two flags per counter position
  int64_t kept = 0;
  for (uint8_t k : one) {
    ASSERT_LE(k, 1);  // every flag written, 0 or 1
    kept += k;
  }
  // Binomial(n, 0.7): sd ≈ 290; 5 sd.
  EXPECT_NEAR(static_cast<double>(kept), 0.7 * n, 1450.0);
  // The two halves of one draw (elements j and m + j) are independent: P(both kept) ≈ 0.49.
  const int64_t m = (n + 1) / 2;
  int64_t both = 0;
  for (int64_t j = 0; j < n - m; ++j) both += one[j] & one[m + j];
  EXPECT_NEAR(static_cast<double>(both) / (n / 2), 0.49, 0.01);
  std::vector<uint8_t> all(1000), refused(1000);
  Rng(3).FillKeep(all.data(), 1000, 0.0);
  EXPECT_EQ(std::count(all.begin(), all.end(), 1), 1000);
  EXPECT_THROW(Rng(3).FillKeep(refused.data(), 1000, 1.0), std::exception);
}

TEST(Rng, ForkedStreamsDiffer) {
  const Rng base(5);
  Rng f1 = base.Fork(1), f2 = base.Fork(2), f1b = base.Fork(1);
  const double a = f1.Uniform();
  EXPECT_EQ(a, f1b.Uniform());
  EXPECT_NE(a, f2.Uniform());
}

}  // namespace
}  // namespace g2p
