#include "learners/policy/keypoints.h"

namespace g2p::learners {

SpatialKeypoints::SpatialKeypoints(int64_t channels, int64_t keypoints, Rng& rng)
    : keypoints_(keypoints), conv_(channels, keypoints, 1, rng) {
  RegisterModule("", &conv_);
}

Var SpatialKeypoints::operator()(const Var& features) const {
  const int64_t n = features.size(0), h = features.size(2), w = features.size(3);
  const Var maps = conv_(features);  // [B, K, H, W]
  return Reshape(SpatialSoftArgmax(Reshape(maps, {n * keypoints_, h, w})), {n, keypoints_, 2});
}

}  // namespace g2p::learners
