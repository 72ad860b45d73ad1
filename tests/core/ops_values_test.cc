// Op forward values against independent computations (naive loops, hand values, PyTorch facts).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <limits>

#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/random/rng.h"
#include "core/tensor/fast_exp.h"
#include "tests/testing/tensors.h"

namespace g2p {
namespace {

using testing::AllClose;
using testing::RandomTensor;

TEST(UpsampleBilinear2x, MatchesPyTorchAlignCornersFalse) {
  // torch.nn.functional.interpolate([[1,2],[3,4]], scale_factor=2, mode="bilinear", align_corners=False)
  const Var x = Constant(Tensor::FromVector({1, 1, 2, 2}, {1, 2, 3, 4}));
  const Tensor want = Tensor::FromVector({1, 1, 4, 4}, {1.0, 1.25, 1.75, 2.0, 1.5, 1.75, 2.25, 2.5,  //
                                                        2.5, 2.75, 3.25, 3.5, 3.0, 3.25, 3.75, 4.0});
  EXPECT_TRUE(AllClose(UpsampleBilinear2x(x).value(), want, 1e-6));
}

// Direct-summation convolution: the definition, independent of im2col and GEMM.
Tensor64 NaiveConv2d(const Tensor64& x, const Tensor64& w, const Tensor64& b, const Conv2dArgs& a) {
  const int64_t n = x.size(0), c = x.size(1), h = x.size(2), wd = x.size(3), o = w.size(0), kh = w.size(2),
                kw = w.size(3);
  const int64_t ho = (h + 2 * a.pad_h - a.dilation_h * (kh - 1) - 1) / a.stride_h + 1;
  const int64_t wo = (wd + 2 * a.pad_w - a.dilation_w * (kw - 1) - 1) / a.stride_w + 1;
  Tensor64 y = Tensor64::Zeros({n, o, ho, wo});
  for (int64_t i = 0; i < n; ++i)
    for (int64_t oc = 0; oc < o; ++oc)
      for (int64_t oy = 0; oy < ho; ++oy)
        for (int64_t ox = 0; ox < wo; ++ox) {
          double s = b.at({oc});
          for (int64_t ic = 0; ic < c; ++ic)
            for (int64_t ky = 0; ky < kh; ++ky)
              for (int64_t kx = 0; kx < kw; ++kx) {
                const int64_t iy = oy * a.stride_h - a.pad_h + ky * a.dilation_h;
                const int64_t ix = ox * a.stride_w - a.pad_w + kx * a.dilation_w;
                if (iy >= 0 && iy < h && ix >= 0 && ix < wd) s += x.at({i, ic, iy, ix}) * w.at({oc, ic, ky, kx});
              }
          y.data()[((i * o + oc) * ho + oy) * wo + ox] = s;
        }
  return y;
}

TEST(Conv2d, MatchesDirectSummation) {
  const Conv2dArgs args{.stride_h = 2, .stride_w = 1, .pad_h = 1, .pad_w = 2, .dilation_h = 1, .dilation_w = 2};
  const Tensor64 x = RandomTensor<double>({5, 3, 7, 6}, 1), w = RandomTensor<double>({4, 3, 3, 2}, 2),
                 b = RandomTensor<double>({4}, 3);
  const Var64 y = Conv2d(Constant(x), Constant(w), Constant(b), args);
  EXPECT_TRUE(AllClose(y.value(), NaiveConv2d(x, w, b, args), 1e-12));
}

TEST(Conv2d, PaddingStrideAndDilationEdgesMatchTheDefinitionBothWays) {
  // Geometries whose kernel offsets read only padding, part padding or no padding, strided and
  // dilated: the forward against direct summation, the input gradient by the adjoint identity
  // <conv(x), g> = <x, ∂/∂x <conv(x), g>>, whose left side the definition computes.
  const Conv2dArgs cases[] = {
      {.pad_h = 0, .pad_w = 2},                                                 // a 1-D conv's k = 5 "same"
      {.stride_h = 1, .stride_w = 3, .pad_h = 1, .pad_w = 4},                   // offsets wholly in padding
      {.stride_h = 2, .stride_w = 2, .pad_h = 2, .pad_w = 3, .dilation_w = 2},  // strided and dilated
      {.stride_h = 1, .stride_w = 2, .pad_h = 0, .pad_w = 3, .dilation_h = 2, .dilation_w = 2}};
  for (const Conv2dArgs& a : cases) {
    const Tensor64 x = RandomTensor<double>({2, 3, 5, 7}, 11), w = RandomTensor<double>({4, 3, 2, 5}, 12),
                   b = RandomTensor<double>({4}, 13);
    const Var64 xv = Parameter(x);
    const Var64 y = Conv2d(xv, Constant(w), Constant(b), a);
    const Tensor64 want = NaiveConv2d(x, w, b, a);
    ASSERT_TRUE(AllClose(y.value(), want, 1e-12)) << a.stride_w << " " << a.pad_w << " " << a.dilation_w;
    const Tensor64 g = RandomTensor<double>(want.shape(), 14);
    Sum(y * Constant(g)).Backward();
    double lhs = 0, rhs = 0;
    const Tensor64 zero_bias = Tensor64::Zeros({4});
    const Tensor64 linear = NaiveConv2d(x, w, zero_bias, a);  // conv(x) without the bias: linear in x
    for (int64_t i = 0; i < g.numel(); ++i) lhs += linear.data()[i] * g.data()[i];
    for (int64_t i = 0; i < x.numel(); ++i) rhs += x.data()[i] * xv.grad().data()[i];
    EXPECT_NEAR(lhs, rhs, 1e-10) << a.stride_w << " " << a.pad_w << " " << a.dilation_w;
  }
}

TEST(TapSum, AfterThePerTapChannelMixingIsTheSameConvolution) {
  // z[n, t·O + o] = Σ_c w[o, c, a, b]·x[n, c] for each tap t = a·k + b; TapSum(z) + b must be the
  // zero-padded k×k convolution of x, for k = 3 and 5 on a non-square map.
  for (const int k : {3, 5}) {
    const int64_t n = 2, c = 3, o = 4, h = 5, wd = 7;
    const Tensor64 x = RandomTensor<double>({n, c, h, wd}, 7), w = RandomTensor<double>({o, c, k, k}, 8),
                   b = RandomTensor<double>({o}, 9);
    Tensor64 z = Tensor64::Zeros({n, k * k * o, h, wd});
    for (int64_t i = 0; i < n; ++i)
      for (int64_t t = 0; t < k * k; ++t)
        for (int64_t oc = 0; oc < o; ++oc)
          for (int64_t ic = 0; ic < c; ++ic)
            for (int64_t p = 0; p < h * wd; ++p)
              z.data()[((i * k * k + t) * o + oc) * h * wd + p] +=
                  w.at({oc, ic, t / k, t % k}) * x.data()[(i * c + ic) * h * wd + p];
    Tensor64 got = TapSum(Constant(z), k).value().Clone();
    for (int64_t p = 0; p < got.numel(); ++p) got.data()[p] += b.at({(p / (h * wd)) % o});
    EXPECT_TRUE(AllClose(got, NaiveConv2d(x, w, b, {.pad_h = k / 2, .pad_w = k / 2}), 1e-12)) << "k = " << k;
  }
}

TEST(ConvTranspose1d, IsTheScatterDefinition) {
  // y[n, co, l·s − p + k·d] += x[n, ci, l] · w[ci, co, k]
  const int stride = 2, pad = 1, out_pad = 1;
  const Tensor64 x = RandomTensor<double>({2, 3, 4}, 4), w = RandomTensor<double>({3, 2, 3}, 5),
                 b = RandomTensor<double>({2}, 6);
  const int64_t lout = (4 - 1) * stride - 2 * pad + (3 - 1) + out_pad + 1;
  Tensor64 want = Tensor64::Zeros({2, 2, lout});
  for (int64_t n = 0; n < 2; ++n)
    for (int64_t co = 0; co < 2; ++co) {
      for (int64_t t = 0; t < lout; ++t) want.data()[(n * 2 + co) * lout + t] = b.at({co});
      for (int64_t ci = 0; ci < 3; ++ci)
        for (int64_t l = 0; l < 4; ++l)
          for (int64_t k = 0; k < 3; ++k) {
            const int64_t t = l * stride - pad + k;
            if (t >= 0 && t < lout) want.data()[(n * 2 + co) * lout + t] += x.at({n, ci, l}) * w.at({ci, co, k});
          }
    }
  EXPECT_TRUE(
      AllClose(ConvTranspose1d(Constant(x), Constant(w), Constant(b), stride, pad, out_pad).value(), want, 1e-12));
}

TEST(Attention, MatchesNaiveSoftmaxWithMaskPerHead) {
  // Two heads of width 4 interleaved in the last axis: head h is columns [4h, 4h + 4).
  const Tensor64 q = RandomTensor<double>({1, 3, 8}, 7), k = RandomTensor<double>({1, 5, 8}, 8),
                 v = RandomTensor<double>({1, 5, 4}, 9);
  Tensor64 mask = Tensor64::Zeros({3, 5});
  mask.data()[4] = -std::numeric_limits<double>::infinity();  // query 0 may not see key 4
  const Tensor64 y = Attention(Constant(q), Constant(k), Constant(v), 2, mask).value();
  for (int64_t h = 0; h < 2; ++h)
    for (int64_t i = 0; i < 3; ++i) {
      std::vector<double> w(5);
      double z = 0;
      for (int64_t j = 0; j < 5; ++j) {
        double s = 0;
        for (int64_t d = 0; d < 4; ++d) s += q.at({0, i, 4 * h + d}) * k.at({0, j, 4 * h + d});
        w[j] = (i == 0 && j == 4) ? 0.0 : std::exp(s / 2.0);
        z += w[j];
      }
      for (int64_t e = 0; e < 2; ++e) {
        double o = 0;
        for (int64_t j = 0; j < 5; ++j) o += w[j] / z * v.at({0, j, 2 * h + e});
        EXPECT_NEAR(y.at({0, i, 2 * h + e}), o, 1e-12);
      }
    }
}

TEST(LayerNorm, OutputHasZeroMeanUnitVariancePerRow) {
  const Var x = Constant(RandomTensor({4, 16}, 10, -3, 5));
  const Var w = Constant(Tensor::Full({16}, 1.0f)), b = Constant(Tensor::Zeros({16}));
  const Tensor y = LayerNorm(x, w, b, 1e-5).value();
  for (int64_t r = 0; r < 4; ++r) {
    double m = 0, v = 0;
    for (int64_t j = 0; j < 16; ++j) m += y.at({r, j});
    m /= 16;
    for (int64_t j = 0; j < 16; ++j) v += (y.at({r, j}) - m) * (y.at({r, j}) - m);
    EXPECT_NEAR(m, 0.0, 1e-5);
    EXPECT_NEAR(v / 16, 1.0, 1e-3);
  }
}

// RMS norm: with unit weights every row has mean square 1 (up to eps), and scaling a row does not
// change it; the weight multiplies each column.
TEST(RmsNorm, RowsHaveUnitMeanSquareAndTheWeightScalesColumns) {
  const Tensor xt = RandomTensor({3, 8}, 11, -2, 4);
  Tensor w = Tensor::Full({8}, 1.0f);
  const Tensor y = RmsNorm(Constant(xt), Constant(w), 1e-8).value();
  const Tensor y10 = RmsNorm(Constant(xt) * 10.0, Constant(w), 1e-8).value();
  for (int64_t r = 0; r < 3; ++r) {
    double ms = 0;
    for (int64_t j = 0; j < 8; ++j) ms += y.at({r, j}) * y.at({r, j});
    EXPECT_NEAR(ms / 8, 1.0, 1e-5);
  }
  EXPECT_TRUE(AllClose(y, y10, 1e-5));
  w.data()[2] = 3.0f;
  const Tensor yw = RmsNorm(Constant(xt), Constant(w), 1e-8).value();
  EXPECT_NEAR(yw.at({1, 2}), 3.0 * y.at({1, 2}), 1e-5);
}

// RoPE as complex multiplication: each pair (x₁ᵢ, x₂ᵢ) is z = x₁ + i·x₂, rotated by e^{iθ} with
// θ = p / 10000^(2i/D), an independent computation of the split-half formula.
TEST(Rope, IsAComplexRotationPerPairAndPreservesDotProductsOfEqualOffsets) {
  const int64_t heads = 2, d = 8, half = d / 2;
  const Tensor x = RandomTensor({1, 3, heads * d}, 12, -1, 1);
  const std::vector<int64_t> pos = {0, 4, 17};
  const Tensor y = Rope(Constant(x), pos, heads).value();
  for (int64_t t = 0; t < 3; ++t)
    for (int64_t h = 0; h < heads; ++h)
      for (int64_t i = 0; i < half; ++i) {
        const double theta = pos[t] / std::pow(10000.0, 2.0 * i / d);
        const std::complex<double> z(x.at({0, t, h * d + i}), x.at({0, t, h * d + half + i}));
        const std::complex<double> r = z * std::polar(1.0, theta);
        EXPECT_NEAR(y.at({0, t, h * d + i}), r.real(), 1e-5);
        EXPECT_NEAR(y.at({0, t, h * d + half + i}), r.imag(), 1e-5);
      }
  // Relative positions: q at p+k and k at p give the same score for any p.
  const Tensor q = RandomTensor({1, 1, d}, 13, -1, 1), k = RandomTensor({1, 1, d}, 14, -1, 1);
  const auto score = [&](int64_t pq, int64_t pk) {
    const Tensor a = Rope(Constant(q), {pq}, 1).value(), b = Rope(Constant(k), {pk}, 1).value();
    double s = 0;
    for (int64_t j = 0; j < d; ++j) s += a.data()[j] * b.data()[j];
    return s;
  };
  EXPECT_NEAR(score(5, 2), score(33, 30), 1e-5);
  EXPECT_GT(std::abs(score(5, 2) - score(5, 4)), 1e-4);
}

// The vectorisable expf against libm over its range, and at its edges: −∞ gives an exact 0 (a
// masked attention score), NaN stays NaN (a diverging run is still caught), large values saturate
// finite.
TEST(ExpOf, FloatIsWithinTwoUlpOfLibmAndKeepsItsEdges) {
  double worst = 0;
  for (float x = -87.0f; x <= 88.0f; x += 0.0137f) {
    const double exact = std::exp(static_cast<double>(x));
    worst = std::max(worst, std::abs(ExpOf(x) - exact) / exact);
  }
  EXPECT_LT(worst, 2.5e-7);
  EXPECT_EQ(ExpOf(-std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_EQ(ExpOf(-100.0f), 0.0f);
  EXPECT_EQ(ExpOf(0.0f), 1.0f);
  EXPECT_TRUE(std::isnan(ExpOf(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(std::isfinite(ExpOf(1000.0f)));
  EXPECT_GT(ExpOf(1000.0f), 1e38f);
  EXPECT_EQ(ExpOf(0.5), std::exp(0.5)) << "double is libm's";
}

TEST(Activations, KnownValues) {
  const Var x = Constant(Tensor::FromVector({3}, {-1.0f, 0.0f, 2.0f}));
  // GELU(x) = x·Φ(x): Φ(−1) = 0.158655, Φ(2) = 0.977250
  EXPECT_TRUE(AllClose(Gelu(x).value(), Tensor::FromVector({3}, {-0.158655f, 0.0f, 1.954500f}), 1e-5));
  // Mish(x) = x·tanh(ln(1 + eˣ)); Mish(2) = 1.943959
  EXPECT_NEAR(Mish(x).value().at({2}), 1.943959, 1e-5);
  // Across the range, in double, against x·tanh(log1p(eˣ)) as PyTorch's Mish computes it.
  std::vector<double> grid;
  for (double v = -30; v <= 30; v += 0.37) grid.push_back(v);
  const Var64 xs = Constant(Tensor64::FromVector({static_cast<int64_t>(grid.size())}, grid));
  const Tensor64 mish = Mish(xs).value();
  for (size_t i = 0; i < grid.size(); ++i)
    EXPECT_NEAR(mish.data()[i], grid[i] * std::tanh(std::log1p(std::exp(grid[i]))), 1e-12 * (1 + std::abs(grid[i])))
        << grid[i];
  EXPECT_NEAR(Softplus(Constant(Tensor::FromVector({1}, {30.0f}))).value().item(), 30.0, 1e-6);
  EXPECT_NEAR(Silu(x).value().at({0}), -1.0 / (1.0 + std::exp(1.0)), 1e-6);
}

TEST(SpatialSoftArgmax, PeakedMapGivesItsCellCentre) {
  Tensor logits = Tensor::Full({1, 8, 8}, -50.0f);
  logits.data()[3 * 8 + 5] = 50.0f;  // row 3, column 5
  const Tensor uv = SpatialSoftArgmax(Constant(logits)).value();
  EXPECT_NEAR(uv.at({0, 0}), 5.5 / 8, 1e-6);
  EXPECT_NEAR(uv.at({0, 1}), 3.5 / 8, 1e-6);
}

TEST(Gather, FollowsTorchGatherSemantics) {
  const Var x = Constant(Tensor::FromVector({2, 3}, {1, 2, 3, 4, 5, 6}));
  // torch.gather(x, 1, [[2, 0], [1, 1]]) = [[3, 1], [5, 5]]
  EXPECT_EQ(Gather(x, 1, {2, 0, 1, 1}, {2, 2}).value().ToVector(), std::vector<float>({3, 1, 5, 5}));
}

TEST(Dropout, KeepsExpectationAndIsIdentityInEval) {
  const Var x = Constant(Tensor::Full({100000}, 1.0f));
  Rng rng(5);
  const Tensor y = Dropout(x, 0.25, rng, true).value();
  double mean = 0;
  int zeros = 0;
  for (int64_t i = 0; i < y.numel(); ++i) {
    mean += y.data()[i];
    zeros += y.data()[i] == 0.0f;
  }
  EXPECT_NEAR(mean / y.numel(), 1.0, 0.01);
  EXPECT_NEAR(zeros / 100000.0, 0.25, 0.01);
  EXPECT_EQ(Dropout(x, 0.25, rng, false).value().data(), x.value().data());
}

// Runs f, which returns the tensors an op computes (values and gradients), at 1 and at 2 threads
// and expects the same bits: every split across threads must keep each element's order of sums.
void ExpectSameBitsAtOneAndTwoThreads(const std::function<std::vector<Tensor>()>& f) {
  std::vector<Tensor> runs[2];
  for (const int threads : {1, 2}) {
    ThreadLimit limit(threads);
    runs[threads - 1] = f();
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (size_t k = 0; k < runs[0].size(); ++k) EXPECT_EQ(runs[0][k].ToVector(), runs[1][k].ToVector()) << "tensor " << k;
}

TEST(MatMul, SplitAcrossThreadsGivesIdenticalBits) {
  const Var a = Constant(RandomTensor({700, 300}, 11)), b = Constant(RandomTensor({300, 200}, 12));
  ExpectSameBitsAtOneAndTwoThreads([&] { return std::vector<Tensor>{MatMul(a, b).value()}; });
}

TEST(AvgPool2d, IsTheWindowMeanCountingPaddingAsPyTorch) {
  // count_include_pad = True: a window's sum over its in-image taps, divided by kernel².
  const int kernel = 3, stride = 2, pad = 1;
  const Tensor64 x = RandomTensor<double>({2, 3, 7, 6}, 21);
  const Tensor64 y = AvgPool2d(Constant(x), kernel, stride, pad).value();
  ASSERT_EQ(y.shape(), (Shape{2, 3, 4, 3}));
  for (int64_t p = 0; p < 6; ++p)
    for (int64_t oy = 0; oy < 4; ++oy)
      for (int64_t ox = 0; ox < 3; ++ox) {
        double s = 0;
        for (int64_t iy = oy * stride - pad; iy < oy * stride - pad + kernel; ++iy)
          for (int64_t ix = ox * stride - pad; ix < ox * stride - pad + kernel; ++ix)
            if (iy >= 0 && iy < 7 && ix >= 0 && ix < 6) s += x.data()[p * 42 + iy * 6 + ix];
        EXPECT_NEAR(y.data()[(p * 4 + oy) * 3 + ox], s / 9.0, 1e-12) << p << " " << oy << " " << ox;
      }
}

// Unpadded windows and global means, bit for bit against a float sum in the definition's order
// (window taps row by row, each multiplied by 1/k²; a plane's cells in order): 21 planes, so
// groups of several planes and a remainder both run.
TEST(Pooling, SumsEachWindowAndPlaneInTheDefinitionsOrder) {
  const Tensor x = RandomTensor({3, 7, 12, 12}, 33);
  const Tensor pooled = AvgPool2d(Constant(x), 4, 4, 0).value(), mean = GlobalAvgPool(Constant(x)).value();
  const float inv = 1.0f / 16.0f;
  for (int64_t p = 0; p < 21; ++p) {
    const float* in = x.data() + p * 144;
    float total = 0;
    for (int64_t i = 0; i < 144; ++i) total += in[i];
    EXPECT_EQ(mean.data()[p], total / 144.0f) << p;
    for (int64_t oy = 0; oy < 3; ++oy)
      for (int64_t ox = 0; ox < 3; ++ox) {
        float s = 0;
        for (int64_t ky = 0; ky < 4; ++ky)
          for (int64_t kx = 0; kx < 4; ++kx) s += inv * in[(oy * 4 + ky) * 12 + ox * 4 + kx];
        EXPECT_EQ(pooled.data()[(p * 3 + oy) * 3 + ox], s) << p << " " << oy << " " << ox;
      }
  }
}

TEST(Pooling, SplitAcrossThreadsGivesIdenticalBits) {
  // Enough planes (the conditioning's 2 frames × batch × 40 channels) to split; forward and backward.
  const Tensor x = RandomTensor({8, 40, 16, 16}, 22), g = RandomTensor({8, 40, 4, 4}, 23);
  ExpectSameBitsAtOneAndTwoThreads([&] {
    Var xv = Parameter(x);
    const Var pooled = AvgPool2d(xv, 4, 4, 0), mean = GlobalAvgPool(xv);
    (Sum(pooled * Constant(g)) + Sum(mean)).Backward();
    return std::vector<Tensor>{pooled.value(), mean.value(), xv.grad()};
  });
}

TEST(Norms, SplitAcrossThreadsGiveIdenticalBits) {
  // Rows and channels enough to split both ways: the affine pass by rows, the weight and bias
  // gradients by columns. Input, weight and bias gradients of all three norms.
  const Tensor x = RandomTensor({600, 256}, 24), xg = RandomTensor({64, 64, 16}, 25);
  const Tensor w = RandomTensor({256}, 26), b = RandomTensor({256}, 27), wg = RandomTensor({64}, 28),
               bg = RandomTensor({64}, 29);
  ExpectSameBitsAtOneAndTwoThreads([&] {
    Var xv = Parameter(x), wv = Parameter(w), bv = Parameter(b), xgv = Parameter(xg), wgv = Parameter(wg),
        bgv = Parameter(bg);
    const Var y = LayerNorm(xv, wv, bv, 1e-5) + RmsNorm(xv, wv, 1e-6);
    const Var z = GroupNorm(xgv, 8, wgv, bgv, 1e-5);
    (Sum(y * y) + Sum(z * z)).Backward();
    return std::vector<Tensor>{y.value(), z.value(),  xv.grad(),  wv.grad(),
                               bv.grad(), xgv.grad(), wgv.grad(), bgv.grad()};
  });
}

TEST(Linear, SplitAcrossThreadsGivesIdenticalBits) {
  // The bias in the packed kernel's store, its gradient summed by column blocks.
  const Tensor x = RandomTensor({700, 96}, 30), w = RandomTensor({300, 96}, 31), b = RandomTensor({300}, 32);
  ExpectSameBitsAtOneAndTwoThreads([&] {
    Var xv = Parameter(x), wv = Parameter(w), bv = Parameter(b);
    const Var y = Linear(xv, wv, bv);
    Sum(y * y).Backward();
    return std::vector<Tensor>{y.value(), xv.grad(), wv.grad(), bv.grad()};
  });
}

TEST(Conv1d, SplitAcrossThreadsGivesIdenticalBits) {
  // The UNet's shape: chunks of samples per GEMM, their weight-gradient sums combined by elements.
  const Tensor x = RandomTensor({64, 64, 16}, 33), w = RandomTensor({64, 64, 5}, 34), b = RandomTensor({64}, 35);
  ExpectSameBitsAtOneAndTwoThreads([&] {
    Var xv = Parameter(x), wv = Parameter(w), bv = Parameter(b);
    const Var y = Conv1d(xv, wv, bv, 1, 2);
    Sum(y * y).Backward();
    return std::vector<Tensor>{y.value(), xv.grad(), wv.grad(), bv.grad()};
  });
}

// A sample's input gradient is the same bits in a batch of 5 (one GEMM 80 columns wide) and of
// 200 (GEMMs of 16 samples, 256 columns): how samples are grouped into GEMMs never changes a sum's
// order (the packed kernel's K blocks alone set it).
TEST(Conv1d, InputGradientOfASampleIsTheSameBitsInAnyBatch) {
  const Tensor x = RandomTensor({200, 48, 16}, 36), w = RandomTensor({40, 48, 5}, 37);
  const auto input_grad = [&](int64_t batch) {
    Var xv = Parameter(Tensor::FromVector({batch, 48, 16}, std::vector<float>(x.data(), x.data() + batch * 48 * 16)));
    const Var y = Conv1d(xv, Constant(w), Var(), 1, 2);
    Sum(y * y).Backward();
    return xv.grad().ToVector();
  };
  const std::vector<float> alone = input_grad(5), among = input_grad(200);
  ASSERT_EQ(alone.size(), 5u * 48 * 16);
  EXPECT_TRUE(std::equal(alone.begin(), alone.end(), among.begin()));
}

TEST(Autodiff, GradientsAccumulateAcrossBackwardCalls) {
  Var w = Parameter(Tensor::FromVector({2}, {1.0f, 2.0f}));
  Sum(w * w).Backward();
  Sum(w * w).Backward();
  EXPECT_EQ(w.grad().ToVector(), std::vector<float>({4.0f, 8.0f}));  // 2 × 2w
  w.ZeroGrad();
  EXPECT_FALSE(w.grad().defined());
}

TEST(Autodiff, NoGradAndDetachRecordNothing) {
  Var w = Parameter(Tensor::Full({3}, 1.0f));
  {
    NoGradGuard guard;
    EXPECT_FALSE((w * w).requires_grad());
  }
  EXPECT_TRUE((w * w).requires_grad());
  EXPECT_FALSE((w.Detach() * w.Detach()).requires_grad());
  // A detached branch carries no gradient: d/dw [w · stop(w)] = stop(w).
  Sum(w * w.Detach()).Backward();
  EXPECT_EQ(w.grad().ToVector(), std::vector<float>({1, 1, 1}));
}

TEST(TopKReadout, FindsBothBlobsWithTheirSoftmaxMass) {
  // Two Gaussian bumps of logits on a 16×16 map: the taller at (row 4, col 11), the other at
  // (12, 3). K = 2 with NMS finds both, strongest first; each (u, v, s) is the window's softmax
  // mass and its centroid, computed here independently.
  Tensor x = Tensor::Zeros({1, 16, 16});
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < 16; ++c)
      x.data()[r * 16 + c] = static_cast<float>(6.0 * std::exp(-((r - 4) * (r - 4) + (c - 11) * (c - 11)) / 2.0) +
                                                4.0 * std::exp(-((r - 12) * (r - 12) + (c - 3) * (c - 3)) / 2.0));
  const Tensor y = TopKReadout(Var(x), 2, 2, 3).value();
  double total = 0;
  for (int i = 0; i < 256; ++i) total += std::exp(x.data()[i]);
  const int centre[2][2] = {{4, 11}, {12, 3}};
  for (int k = 0; k < 2; ++k) {
    double s = 0, u = 0, v = 0;
    for (int r = centre[k][0] - 2; r <= centre[k][0] + 2; ++r)
      for (int c = centre[k][1] - 2; c <= centre[k][1] + 2; ++c) {
        const double p = std::exp(x.data()[r * 16 + c]) / total;
        s += p, u += p * (c + 0.5) / 16, v += p * (r + 0.5) / 16;
      }
    EXPECT_NEAR(y.data()[3 * k + 0], u / s, 1e-5) << k;
    EXPECT_NEAR(y.data()[3 * k + 1], v / s, 1e-5) << k;
    EXPECT_NEAR(y.data()[3 * k + 2], s, 1e-5) << k;
  }
  EXPECT_NEAR(y.data()[0], 11.5 / 16, 1e-3);  // symmetric bump: the centroid is the cell centre
  EXPECT_GT(y.data()[2], y.data()[5]);        // the taller bump carries more mass
}

}  // namespace
}  // namespace g2p
