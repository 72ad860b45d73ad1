// GEMM (packed AVX-512 float kernel and Eigen) against a naive triple loop.
#include <gtest/gtest.h>

#include <array>

#include "core/parallel/parallel.h"
#include "core/tensor/gemm.h"
#include "tests/testing/tensors.h"

namespace g2p {
namespace {

struct GemmCase {
  int64_t m, n, k;
  bool ta, tb;
  float alpha, beta;
};

void PrintTo(const GemmCase& c, std::ostream* os) {
  *os << c.m << "x" << c.n << "x" << c.k << (c.ta ? " Aᵀ" : "") << (c.tb ? " Bᵀ" : "") << " α" << c.alpha << " β"
      << c.beta;
}

class GemmVsNaive : public ::testing::TestWithParam<GemmCase> {};

TEST_P(GemmVsNaive, AgreesWithTripleLoop) {
  const GemmCase c = GetParam();
  // Stored shapes, with a padded leading dimension to exercise lda/ldb/ldc.
  const int64_t ar = c.ta ? c.k : c.m, ac = c.ta ? c.m : c.k, br = c.tb ? c.n : c.k, bc = c.tb ? c.k : c.n;
  const int64_t lda = ac + 3, ldb = bc + 5, ldc = c.n + 7;
  const Tensor a = testing::RandomTensor({ar, lda}, 1), b = testing::RandomTensor({br, ldb}, 2);
  const Tensor c0 = testing::RandomTensor({c.m, ldc}, 3);
  Tensor got = c0.Clone();
  Gemm<float>(c.ta, c.tb, c.m, c.n, c.k, c.alpha, a.data(), lda, b.data(), ldb, c.beta, got.data(), ldc);
  for (int64_t i = 0; i < c.m; ++i)
    for (int64_t j = 0; j < ldc; ++j) {
      if (j >= c.n) {  // outside C's columns nothing may change
        ASSERT_EQ(got.at({i, j}), c0.at({i, j}));
        continue;
      }
      double s = 0;
      for (int64_t p = 0; p < c.k; ++p)
        s += static_cast<double>(c.ta ? a.at({p, i}) : a.at({i, p})) * (c.tb ? b.at({j, p}) : b.at({p, j}));
      const double want = c.alpha * s + (c.beta == 0 ? 0.0 : c.beta * c0.at({i, j}));
      ASSERT_NEAR(got.at({i, j}), want, 1e-4 * (1 + std::abs(want)) * std::sqrt(static_cast<double>(c.k)))
          << i << "," << j;
    }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, GemmVsNaive,
    ::testing::Values(GemmCase{1, 1, 1, false, false, 1, 0}, GemmCase{5, 7, 3, false, false, 1, 0},
                      GemmCase{37, 45, 300, false, false, 1, 0}, GemmCase{100, 70, 513, false, true, 0.5f, 0},
                      GemmCase{97, 129, 260, true, false, 1, 1}, GemmCase{130, 33, 77, true, true, -2, 0.5f},
                      GemmCase{256, 3100, 40, false, false, 1, 1}, GemmCase{24, 64, 1024, false, true, 1, 0},
                      GemmCase{13, 31, 64, false, false, 1, 0}, GemmCase{300, 257, 0, false, false, 1, 0.25f},
                      // Narrow products (n ≤ 16: dot products in blocks of 4, 2 or 1 rows), with a
                      // tail past the vector body, rows left over after the blocks, and β.
                      GemmCase{256, 4, 1283, false, false, 1, 0}, GemmCase{64, 16, 640, false, false, 0.5f, 1},
                      GemmCase{9, 13, 37, false, false, -1, 0.25f}, GemmCase{3, 8, 15, false, false, 1, 0},
                      GemmCase{7, 3, 100, false, false, 1, 0.5f}, GemmCase{5, 6, 50, false, false, 2, 0},
                      // Short K and full vectors (the row form), and a transposed A (Eigen).
                      GemmCase{48, 16, 48, false, false, 1, 0}, GemmCase{21, 12, 20, false, false, 1, 1},
                      GemmCase{40, 16, 48, true, false, 1, 0}, GemmCase{13, 5, 300, true, false, 0.5f, 1},
                      // A few vectors of columns (the wide row form, 2 to 6 vectors), and small
                      // transposed operands staged row-major for the row forms: one head's
                      // attention scores (Bᵀ), its value and key gradients (Aᵀ), both at once.
                      GemmCase{50, 17, 33, false, false, 1, 0}, GemmCase{9, 96, 7, false, false, -1, 0.5f},
                      GemmCase{66, 66, 16, false, true, 0.25f, 0}, GemmCase{66, 16, 66, true, false, 1, 0},
                      GemmCase{23, 40, 20, true, true, 1, 1}, GemmCase{20, 70, 256, false, false, 1, 0}));

TEST(Gemm, NanInOutputIsIgnoredWhenBetaIsZero) {
  // beta = 0 means C is write-only (BLAS semantics): garbage there must not leak in.
  const Tensor a = testing::RandomTensor({64, 64}, 4), b = testing::RandomTensor({64, 64}, 5);
  Tensor c = Tensor::Full({64, 64}, std::numeric_limits<float>::quiet_NaN());
  Gemm<float>(false, false, 64, 64, 64, 1.0f, a.data(), 64, b.data(), 64, 0.0f, c.data(), 64);
  for (float v : c.ToVector()) ASSERT_FALSE(std::isnan(v));
}

TEST(Gemm, IdenticalBitsForAnyThreadCount) {
  // A wide product (the packed kernel), a narrow one (row blocks of the dot-product kernel), both
  // big enough to be split between threads, and a weight gradient's shape, Aᵀ·B with few rows and
  // a long K, whose row blocks 2 threads split by columns too: none may change a bit.
  struct Case {
    int64_t m, n, k;
    bool ta;
  };
  for (const Case c : {Case{500, 300, 700, false}, Case{514, 4, 1283, false}, Case{128, 160, 700, true}}) {
    const Tensor a = testing::RandomTensor(c.ta ? Shape{c.k, c.m} : Shape{c.m, c.k}, 6);
    const Tensor b = testing::RandomTensor({c.k, c.n}, 7);
    auto run = [&](int threads) {
      ThreadLimit limit(threads);
      Tensor out = Tensor::Empty({c.m, c.n});
      Gemm<float>(c.ta, false, c.m, c.n, c.k, 1.0f, a.data(), c.ta ? c.m : c.k, b.data(), c.n, 0.0f, out.data(), c.n);
      return out.ToVector();
    };
    EXPECT_EQ(run(1), run(2)) << c.m << "x" << c.n << "x" << c.k << (c.ta ? " Aᵀ" : "");
  }
}

// Every product's m·n·k counted once while a GemmCount lives, whichever path runs it (packed,
// row forms, Eigen; GemmBias's pre-fill path goes through Gemm), on any thread, and nothing
// outside its lifetime.
TEST(GemmCount, CountsEveryProductOnceWhileAlive) {
  const Tensor a = testing::RandomTensor({300, 300}, 12), b = testing::RandomTensor({300, 300}, 13);
  Tensor c = Tensor::Empty({300, 300});
  const auto gemm = [&](int64_t m, int64_t n, int64_t k, bool ta, bool tb) {
    Gemm<float>(ta, tb, m, n, k, 1.0f, a.data(), 300, b.data(), 300, 0.0f, c.data(), 300);
  };
  gemm(200, 200, 200, false, false);  // before: not counted
  int64_t counted = 0;
  {
    const GemmCount count;
    gemm(200, 200, 200, false, false);  // packed
    gemm(66, 66, 16, false, true);      // row form
    gemm(37, 45, 300, false, false);    // Eigen
    GemmSerial<float>(true, false, 66, 16, 66, 1.0f, a.data(), 300, b.data(), 300, 0.0f, c.data(), 300);
    GemmBias<float>(false, true, 100, 70, 50, a.data(), 300, b.data(), 300, b.data(), c.data(), 300);  // packed
    GemmBias<float>(false, false, 5, 7, 3, a.data(), 300, b.data(), 300, b.data(), c.data(), 300);     // pre-fill
    ParallelFor(4, 1, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i)
        GemmSerial<float>(false, false, 10, 10, 10, 1.0f, a.data(), 300, b.data(), 300, 0.0f, c.data() + i * 3000, 300);
    });
    counted = count.multiply_adds();
  }
  gemm(200, 200, 200, false, false);  // after: not counted
  EXPECT_EQ(counted, 200 * 200 * 200 + 66 * 66 * 16 + 37 * 45 * 300 + 66 * 16 * 66 + 100 * 70 * 50 + 5 * 7 * 3 +
                         4 * 10 * 10 * 10);
  const GemmCount again;  // the first one ended, so a second may start
  EXPECT_THROW(GemmCount(), std::exception);
}

// The packed kernel reads a row-major A in place and packs a transposed one; both sum each C
// element's products in the same order, so A·B and (Aᵀ stored)ᵀ·B agree to the bit — with a
// short last row panel, several K blocks and a padded leading dimension.
TEST(Gemm, RowMajorAInPlaceGivesThePackedBits) {
  for (const auto [m, n, k] : {std::array<int64_t, 3>{37, 45, 300}, {100, 70, 513}, {12, 32, 800}}) {
    const int64_t lda = k + 3;
    const Tensor a = testing::RandomTensor({m, lda}, 8), b = testing::RandomTensor({k, n}, 9);
    Tensor at = Tensor::Empty({k, m});  // Aᵀ stored, so Gemm(ta) packs it
    for (int64_t i = 0; i < m; ++i)
      for (int64_t p = 0; p < k; ++p) at.data()[p * m + i] = a.data()[i * lda + p];
    Tensor direct = Tensor::Empty({m, n}), packed = Tensor::Empty({m, n});
    Gemm<float>(false, false, m, n, k, 1.5f, a.data(), lda, b.data(), n, 0.0f, direct.data(), n);
    Gemm<float>(true, false, m, n, k, 1.5f, at.data(), m, b.data(), n, 0.0f, packed.data(), n);
    EXPECT_EQ(direct.ToVector(), packed.ToVector()) << m << "x" << n << "x" << k;
  }
}

TEST(Gemm, TransposedBGivesTheBitsOfBStoredTransposed) {
  // op(B) = Bᵀ is packed by 16×16 register transposes (k blocks of 16, a scalar tail, partial
  // panels scalar); a B stored the other way is packed by copies. Same panels, same bits.
  for (const auto [m, n, k] : {std::array<int64_t, 3>{37, 96, 300}, {100, 70, 513}, {12, 33, 47}, {5, 64, 16}}) {
    const int64_t ldb = k + 5;
    const Tensor a = testing::RandomTensor({m, k}, 10), bt = testing::RandomTensor({n, ldb}, 11);
    Tensor b = Tensor::Empty({k, n});
    for (int64_t j = 0; j < n; ++j)
      for (int64_t p = 0; p < k; ++p) b.data()[p * n + j] = bt.data()[j * ldb + p];
    Tensor direct = Tensor::Empty({m, n}), transposed = Tensor::Empty({m, n});
    Gemm<float>(false, false, m, n, k, 1.0f, a.data(), k, b.data(), n, 0.0f, direct.data(), n);
    Gemm<float>(false, true, m, n, k, 1.0f, a.data(), k, bt.data(), ldb, 0.0f, transposed.data(), n);
    EXPECT_EQ(direct.ToVector(), transposed.ToVector()) << m << "x" << n << "x" << k;
  }
}

TEST(GemmBias, GivesTheBitsOfCPrefilledWithTheBias) {
  // Packed shapes (one and several K blocks, a partial column panel, a transposed B as in x·Wᵀ)
  // and a small one that stays on the pre-fill path; C starts as NaN, which must not leak in.
  for (const auto [m, n, k] : {std::array<int64_t, 3>{100, 70, 300}, {37, 256, 64}, {64, 40, 513}, {5, 7, 3}}) {
    for (const bool tb : {false, true}) {
      const Tensor a = testing::RandomTensor({m, k}, 12),
                   b = tb ? testing::RandomTensor({n, k}, 13) : testing::RandomTensor({k, n}, 13);
      const Tensor bias = testing::RandomTensor({n}, 14);
      const int64_t ldb = tb ? k : n;
      Tensor want = Tensor::Empty({m, n}), got = Tensor::Full({m, n}, std::numeric_limits<float>::quiet_NaN());
      for (int64_t r = 0; r < m; ++r) std::copy(bias.data(), bias.data() + n, want.data() + r * n);
      Gemm<float>(false, tb, m, n, k, 1.0f, a.data(), k, b.data(), ldb, 1.0f, want.data(), n);
      GemmBias<float>(false, tb, m, n, k, a.data(), k, b.data(), ldb, bias.data(), got.data(), n);
      EXPECT_EQ(want.ToVector(), got.ToVector()) << m << "x" << n << "x" << k << (tb ? " Bᵀ" : "");
    }
  }
}

}  // namespace
}  // namespace g2p
