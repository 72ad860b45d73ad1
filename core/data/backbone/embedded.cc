// The embedded backbone: per-patch statistics on a 16×16 grid (see backbone.h).
//   0–2   mean RGB            3–5   RGB standard deviation
//   6–8   mean RGB, 3×3 patches around    9–11  mean RGB, 5×5 patches around
//   12–19 gradient-orientation histogram (8 unsigned bins, magnitude-weighted, normalised)
//   20–27 the same over 3×3 patches       28    mean gradient magnitude
//   29–30 |DoG| at σ≈1 and σ≈2 (patch means of box-filter differences)   31 |Laplacian|
//   32–33 colour opponency R−G and B−(R+G)/2    34 saturation    35 luminance
//   36–37 patch centre x, y in [−1, 1]          38–39 luminance mean over 3×3 / 5×5 patches
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/data/backbone/backbone.h"
#include "core/data/backbone/resample.h"

namespace g2p {
namespace {

constexpr int kSize = 128, kPatch = kSize / kFeatureGrid, kBins = 8;

std::vector<float> BoxBlur(const std::vector<float>& img, int r) {  // (2r+1)² mean, clamped edges
  std::vector<float> tmp(img.size()), out(img.size());
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      float s = 0;
      for (int d = -r; d <= r; ++d) s += img[y * kSize + std::clamp(x + d, 0, kSize - 1)];
      tmp[y * kSize + x] = s / (2 * r + 1);
    }
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      float s = 0;
      for (int d = -r; d <= r; ++d) s += tmp[std::clamp(y + d, 0, kSize - 1) * kSize + x];
      out[y * kSize + x] = s / (2 * r + 1);
    }
  return out;
}

// Mean of a per-pixel map over each patch: [16×16].
std::vector<float> PatchMean(const std::vector<float>& img) {
  std::vector<float> out(kFeatureGrid * kFeatureGrid, 0.0f);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) out[(y / kPatch) * kFeatureGrid + x / kPatch] += img[y * kSize + x];
  for (float& v : out) v /= kPatch * kPatch;
  return out;
}

// Mean over (2r+1)² patches around each patch (clamped), on the grid.
std::vector<float> GridPool(const std::vector<float>& g, int r) {
  std::vector<float> out(g.size());
  for (int y = 0; y < kFeatureGrid; ++y)
    for (int x = 0; x < kFeatureGrid; ++x) {
      float s = 0;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          s += g[std::clamp(y + dy, 0, kFeatureGrid - 1) * kFeatureGrid + std::clamp(x + dx, 0, kFeatureGrid - 1)];
      out[y * kFeatureGrid + x] = s / ((2 * r + 1) * (2 * r + 1));
    }
  return out;
}

class EmbeddedBackbone final : public Backbone {
 public:
  std::string name() const override { return "embedded"; }
  int64_t channels() const override { return kEmbeddedChannels; }

  Tensor Features(const uint8_t* rgb, int width, int height) const override {
    const auto planes = ResamplePlanes(rgb, width, height, kSize);
    constexpr int G = kFeatureGrid * kFeatureGrid;
    Tensor out = Tensor::Zeros({kEmbeddedChannels, kFeatureGrid, kFeatureGrid});
    float* f = out.data();
    auto put = [&](int channel, const std::vector<float>& grid) {
      std::copy(grid.begin(), grid.end(), f + channel * G);
    };
    std::vector<float> lum(kSize * kSize), sat(kSize * kSize), rg(kSize * kSize), by(kSize * kSize);
    for (int i = 0; i < kSize * kSize; ++i) {
      const float r = planes[0][i], g = planes[1][i], b = planes[2][i];
      lum[i] = 0.299f * r + 0.587f * g + 0.114f * b;
      const float mx = std::max({r, g, b}), mn = std::min({r, g, b});
      sat[i] = mx > 1e-6f ? (mx - mn) / mx : 0.0f;
      rg[i] = r - g;
      by[i] = b - 0.5f * (r + g);
    }
    for (int c = 0; c < 3; ++c) {
      const std::vector<float> mean = PatchMean(planes[c]);
      std::vector<float> sq(kSize * kSize);
      for (int i = 0; i < kSize * kSize; ++i) sq[i] = planes[c][i] * planes[c][i];
      const std::vector<float> mean_sq = PatchMean(sq);
      std::vector<float> sd(G);
      for (int i = 0; i < G; ++i) sd[i] = std::sqrt(std::max(0.0f, mean_sq[i] - mean[i] * mean[i]));
      put(c, mean);
      put(3 + c, sd);
      put(6 + c, GridPool(mean, 1));
      put(9 + c, GridPool(mean, 2));
    }
    // Oriented gradients on luminance.
    std::vector<std::vector<float>> hist(kBins, std::vector<float>(G, 0.0f));
    std::vector<float> magnitude(kSize * kSize, 0.0f);
    for (int y = 1; y < kSize - 1; ++y)
      for (int x = 1; x < kSize - 1; ++x) {
        const float gx = lum[y * kSize + x + 1] - lum[y * kSize + x - 1];
        const float gy = lum[(y + 1) * kSize + x] - lum[(y - 1) * kSize + x];
        const float m = std::hypot(gx, gy);
        magnitude[y * kSize + x] = m;
        float angle = std::atan2(gy, gx);
        if (angle < 0) angle += static_cast<float>(std::numbers::pi);
        const int bin = std::min(kBins - 1, static_cast<int>(angle / std::numbers::pi * kBins));
        hist[bin][(y / kPatch) * kFeatureGrid + x / kPatch] += m;
      }
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::vector<float>> h(kBins);
      for (int b = 0; b < kBins; ++b) h[b] = pass == 0 ? hist[b] : GridPool(hist[b], 1);
      for (int i = 0; i < G; ++i) {
        float total = 1e-3f;
        for (int b = 0; b < kBins; ++b) total += h[b][i];
        for (int b = 0; b < kBins; ++b) h[b][i] /= total;
      }
      for (int b = 0; b < kBins; ++b) put(12 + 8 * pass + b, h[b]);
    }
    put(28, PatchMean(magnitude));
    // A fixed filter bank: differences of box blurs (≈ DoG) and a Laplacian, rectified.
    const std::vector<float> b1 = BoxBlur(lum, 1), b2 = BoxBlur(lum, 2), b4 = BoxBlur(lum, 4);
    std::vector<float> dog1(kSize * kSize), dog2(kSize * kSize), lap(kSize * kSize);
    for (int i = 0; i < kSize * kSize; ++i) {
      dog1[i] = 4.0f * std::abs(b1[i] - b2[i]);
      dog2[i] = 4.0f * std::abs(b2[i] - b4[i]);
      lap[i] = 4.0f * std::abs(lum[i] - b1[i]);
    }
    put(29, PatchMean(dog1));
    put(30, PatchMean(dog2));
    put(31, PatchMean(lap));
    put(32, PatchMean(rg));
    put(33, PatchMean(by));
    put(34, PatchMean(sat));
    const std::vector<float> lum_grid = PatchMean(lum);
    put(35, lum_grid);
    for (int y = 0; y < kFeatureGrid; ++y)
      for (int x = 0; x < kFeatureGrid; ++x) {
        f[36 * G + y * kFeatureGrid + x] = (x + 0.5f) / kFeatureGrid * 2 - 1;
        f[37 * G + y * kFeatureGrid + x] = (y + 0.5f) / kFeatureGrid * 2 - 1;
      }
    put(38, GridPool(lum_grid, 1));
    put(39, GridPool(lum_grid, 2));
    return out;
  }
};

}  // namespace

std::unique_ptr<Backbone> MakeEmbeddedBackbone() {
  return std::make_unique<EmbeddedBackbone>();
}

}  // namespace g2p
