#include "learners/policy/keypoints.h"

#include "core/autodiff/ops.h"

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

Var KeypointTokens(const SpatialKeypoints& keypoints, const nn::Linear& proj, const Tensor& features, int camera) {
  const Var uv = keypoints(Var(features));  // [B, K, 2]
  const Var which = Constant(Tensor::Full({features.size(0), keypoints.keypoints(), 1}, static_cast<float>(camera)));
  return proj(Concat(std::vector<Var>{uv, which}, 2));
}

}  // namespace g2p::learners
