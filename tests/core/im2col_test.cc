// im2col and its adjoint against their definitions, element for element and bit for bit, over
// every small geometry: strides, paddings, dilations and kernels that leave padding on either
// side, on neither, or make whole rows padding.
#include <gtest/gtest.h>

#include <vector>

#include "core/autodiff/im2col.h"
#include "core/random/rng.h"

namespace g2p {
namespace {

// Every geometry with an output, 1-D (h = 1) and 2-D, small enough to enumerate.
std::vector<ConvGeometry> SmallGeometries() {
  std::vector<ConvGeometry> out;
  for (int64_t h : {1, 3})
    for (int64_t w : {1, 2, 5, 9})
      for (int64_t k = 1; k <= 5; ++k)
        for (int64_t s = 1; s <= 3; ++s)
          for (int64_t p = 0; p <= 3; ++p)
            for (int64_t d = 1; d <= 2; ++d) {
              const int64_t kh = h == 1 ? 1 : std::min<int64_t>(k, 3), ph = h == 1 ? 0 : p % 2;
              if (w + 2 * p - d * (k - 1) - 1 < 0 || h + 2 * ph - d * (kh - 1) - 1 < 0) continue;
              out.push_back(MakeConvGeometry(2, h, w, kh, k, 1 + (s == 3), s, ph, p, d, d));
            }
  return out;
}

std::vector<float> Random(int64_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> v(n);
  for (auto& x : v) x = static_cast<float>(rng.Normal());
  return v;
}

// The input column of output (oy, ox) under tap (ki, kj), or −1 where it is padding.
int64_t Source(const ConvGeometry& g, int64_t ki, int64_t kj, int64_t oy, int64_t ox) {
  const int64_t iy = oy * g.sh - g.ph + ki * g.dh, ix = ox * g.sw - g.pw + kj * g.dw;
  return iy < 0 || iy >= g.h || ix < 0 || ix >= g.w ? -1 : iy * g.w + ix;
}

TEST(Im2Col, EqualsTheDefinitionOnEverySmallGeometry) {
  const auto geometries = SmallGeometries();
  ASSERT_GT(geometries.size(), 300u);
  for (const ConvGeometry& g : geometries) {
    const int64_t ld = g.cols() + 3;  // wider than one sample's columns, as a chunk's are
    const std::vector<float> image = Random(g.c * g.h * g.w, 1);
    std::vector<float> cols(g.rows() * ld, -7.f);
    Im2Col(image.data(), g, cols.data(), ld);
    for (int64_t ch = 0; ch < g.c; ++ch)
      for (int64_t ki = 0; ki < g.kh; ++ki)
        for (int64_t kj = 0; kj < g.kw; ++kj)
          for (int64_t oy = 0; oy < g.ho; ++oy)
            for (int64_t ox = 0; ox < g.wo; ++ox) {
              const int64_t src = Source(g, ki, kj, oy, ox);
              const float want = src < 0 ? 0.f : image[ch * g.h * g.w + src];
              ASSERT_EQ(cols[((ch * g.kh + ki) * g.kw + kj) * ld + oy * g.wo + ox], want)
                  << "w " << g.w << " k " << g.kw << " s " << g.sw << " p " << g.pw << " d " << g.dw;
            }
    for (int64_t r = 0; r < g.rows(); ++r)  // nothing written past a row's columns
      for (int64_t j = g.cols(); j < ld; ++j) ASSERT_EQ(cols[r * ld + j], -7.f);
  }
}

// The fold adds in the order a bounds-tested loop over (channel, tap, output) would: bit-equal.
TEST(Col2ImAdd, EqualsTheDefinitionBitForBitOnEverySmallGeometry) {
  for (const ConvGeometry& g : SmallGeometries()) {
    const int64_t ld = g.cols() + 2;
    const std::vector<float> cols = Random(g.rows() * ld, 2), start = Random(g.c * g.h * g.w, 3);
    std::vector<float> got = start, want = start;
    Col2ImAdd(cols.data(), g, got.data(), ld);
    for (int64_t ch = 0; ch < g.c; ++ch)
      for (int64_t ki = 0; ki < g.kh; ++ki)
        for (int64_t kj = 0; kj < g.kw; ++kj)
          for (int64_t oy = 0; oy < g.ho; ++oy)
            for (int64_t ox = 0; ox < g.wo; ++ox)
              if (const int64_t src = Source(g, ki, kj, oy, ox); src >= 0)
                want[ch * g.h * g.w + src] += cols[((ch * g.kh + ki) * g.kw + kj) * ld + oy * g.wo + ox];
    for (size_t i = 0; i < want.size(); ++i)
      ASSERT_EQ(got[i], want[i]) << "w " << g.w << " k " << g.kw << " s " << g.sw << " p " << g.pw << " d " << g.dw;
  }
}

}  // namespace
}  // namespace g2p
