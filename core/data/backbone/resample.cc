// Area resampling (resample.h).
#include "core/data/backbone/resample.h"

#include <algorithm>

namespace g2p {

std::array<std::vector<float>, 3> ResamplePlanes(const uint8_t* rgb, int w, int h, int size) {
  std::array<std::vector<float>, 3> out;
  for (auto& p : out) p.assign(static_cast<size_t>(size) * size, 0.0f);
  for (int y = 0; y < size; ++y) {
    const int y0 = y * h / size, y1 = std::max(y0 + 1, (y + 1) * h / size);
    for (int x = 0; x < size; ++x) {
      const int x0 = x * w / size, x1 = std::max(x0 + 1, (x + 1) * w / size);
      float sum[3] = {0, 0, 0};
      for (int yy = y0; yy < y1; ++yy)
        for (int xx = x0; xx < x1; ++xx)
          for (int c = 0; c < 3; ++c) sum[c] += rgb[(static_cast<size_t>(yy) * w + xx) * 3 + c];
      const float n = 255.0f * (y1 - y0) * (x1 - x0);
      for (int c = 0; c < 3; ++c) out[c][static_cast<size_t>(y) * size + x] = sum[c] / n;
    }
  }
  return out;
}

}  // namespace g2p
