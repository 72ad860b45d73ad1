// Random-shift augmentation of backbone feature maps (see the header).
#include "learners/policy/feature_shift.h"

#include <algorithm>
#include <vector>

#include "core/util/check.h"

namespace g2p::learners {

void RandomShift(Tensor& maps, int64_t max_shift, Rng& rng) {
  G2P_CHECK(max_shift >= 0, max_shift);
  if (max_shift == 0) return;
  G2P_CHECK(maps.dim() == 4 && maps.is_contiguous(), maps.dim());
  const int64_t n = maps.size(0), c = maps.size(1), h = maps.size(2), w = maps.size(3);
  std::vector<float> src(c * h * w);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t dy = rng.Integer(-max_shift, max_shift + 1), dx = rng.Integer(-max_shift, max_shift + 1);
    if (dy == 0 && dx == 0) continue;
    float* row = maps.data() + i * c * h * w;
    std::copy_n(row, src.size(), src.data());
    for (int64_t ch = 0; ch < c; ++ch)
      for (int64_t y = 0; y < h; ++y) {
        const float* from = src.data() + (ch * h + std::clamp(y + dy, int64_t{0}, h - 1)) * w;
        float* to = row + (ch * h + y) * w;
        for (int64_t x = 0; x < w; ++x) to[x] = from[std::clamp(x + dx, int64_t{0}, w - 1)];
      }
  }
}

}  // namespace g2p::learners
