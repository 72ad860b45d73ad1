// Learned keypoints (robomimic's SpatialSoftmax, which Diffusion Policy's image encoder uses): a
// 1×1 conv to K maps over a camera's [C, 16, 16] backbone features, then the soft-argmax of each
// map → K (u, v) in (0, 1). They localise below a pooled token's cell, which grasps need.
#pragma once

#include "core/nn/layers.h"

namespace g2p::learners {

class SpatialKeypoints final : public Module {
 public:
  SpatialKeypoints(int64_t channels, int64_t keypoints, Rng& rng);
  Var operator()(const Var& features) const;  // [B, C, H, W] → [B, K, 2]
  int64_t keypoints() const { return keypoints_; }

 private:
  int64_t keypoints_;
  nn::Conv2d conv_;  // its "weight" and "bias" are this module's own
};

// One camera's keypoints as transformer tokens: each (u, v) with the camera's index, projected
// by `proj` (a Linear from 3) → [B, K, d]. ACT and the VLA share it.
Var KeypointTokens(const SpatialKeypoints& keypoints, const nn::Linear& proj, const Tensor& features, int camera);

}  // namespace g2p::learners
