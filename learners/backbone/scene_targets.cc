// Dense labels of a render (scene_targets.h).
#include "learners/backbone/scene_targets.h"

#include <algorithm>
#include <cmath>

#include "core/data/backbone/backbone.h"
#include "core/util/check.h"

namespace g2p::backbone {

void SceneTargets(const int32_t* mask, const float* depth, int classes, float* out) {
  constexpr int S = kTargetSize, G = kFeatureGrid, block = S / (2 * G);  // 4 pixels a sub-cell side
  constexpr int64_t plane = kSubCells * G * G;
  const int64_t quantities = TargetQuantities(classes);
  std::fill(out, out + quantities * plane, 0.0f);
  constexpr float per_pixel = 1.0f / (block * block);
  for (int y = 0; y < S; ++y)
    for (int x = 0; x < S; ++x) {
      const int32_t c = mask[y * S + x];
      if (c < 0 || c >= classes) G2P_FAIL("scene mask: class ", c, " at (", x, ", ", y, ") outside [0, ", classes, ")");
      const int cy = y / block, cx = x / block;  // 32×32 cell → feature cell and sub-cell
      const int64_t at = ((cy % 2) * 2 + cx % 2) * G * G + (cy / 2) * G + cx / 2;
      out[c * plane + at] += per_pixel;
      const float d = depth[y * S + x];
      if (d > 0) {
        out[LogDepthIndex(classes) * plane + at] += std::log(d);
        out[DepthValidIndex(classes) * plane + at] += per_pixel;
      }
      const bool boundary = (x + 1 < S && mask[y * S + x + 1] != c) || (y + 1 < S && mask[(y + 1) * S + x] != c) ||
                            (x > 0 && mask[y * S + x - 1] != c) || (y > 0 && mask[(y - 1) * S + x] != c);
      if (boundary) out[BoundaryIndex(classes) * plane + at] += per_pixel;
    }
  for (int64_t i = 0; i < plane; ++i) {  // sum of log-depths → their mean over the pixels that hit
    const float valid = out[DepthValidIndex(classes) * plane + i] * (block * block);
    float& d = out[LogDepthIndex(classes) * plane + i];
    d = valid > 0 ? d / valid : 0.0f;
  }
}

}  // namespace g2p::backbone
