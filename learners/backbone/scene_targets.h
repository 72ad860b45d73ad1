// The dense labels the learned backbone is trained on, from a render's free outputs: per cell of
// a 32×32 grid (4×4 pixels of a 128×128 image, i.e. 2×2 sub-cells of each of the backbone's
// 16×16 feature cells) the fraction of its pixels of each semantic class, the mean log-depth of
// the pixels that hit something and their fraction, and the fraction of pixels on a boundary
// between two classes. The layout matches the training head's output: [Q, 4, 16, 16], Q the
// quantity (classes…, log-depth, depth-valid, boundary), 4 the sub-cell (sy·2 + sx).
#pragma once

#include <cstdint>

#include "core/tensor/tensor.h"

namespace g2p::backbone {

inline constexpr int kTargetSize = 128;  // pixels a side of the labelled image
inline constexpr int kSubCells = 4;      // 2×2 per feature cell

// Quantities per sub-cell beyond the classes.
inline int64_t TargetQuantities(int classes) {
  return classes + 3;
}
inline int64_t LogDepthIndex(int classes) {
  return classes;
}
inline int64_t DepthValidIndex(int classes) {
  return classes + 1;
}
inline int64_t BoundaryIndex(int classes) {
  return classes + 2;
}

// mask: 128×128 class ids in [0, classes); depth: 128×128 metres, 0 where nothing was hit.
// Writes TargetQuantities(classes) × 4 × 16 × 16 floats to out. Throws on a class id out of range.
void SceneTargets(const int32_t* mask, const float* depth, int classes, float* out);

}  // namespace g2p::backbone
