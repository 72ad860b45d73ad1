// Learned keypoints (robomimic's SpatialSoftmax, which Diffusion Policy's image encoder uses): a
// 1×1 conv to K maps over a camera's [C, 16, 16] backbone features, then the soft-argmax of each
// map → K (u, v) in (0, 1). They localise below a pooled token's cell, which grasps need.
//
// The backbone is frozen, so a 1×1 conv can only weigh each cell's own features. With `hidden`
// > 0 a trainable 3×3 conv to `hidden` channels and a ReLU come first (robomimic's encoders
// train a conv stack before the spatial softmax): a map can then respond to a small object's
// neighbourhood — a box's edge beside the table's colour — rather than to one cell's statistics.
#pragma once

#include <memory>

#include "core/nn/layers.h"

namespace g2p::learners {

class SpatialKeypoints final : public Module {
 public:
  SpatialKeypoints(int64_t channels, int64_t keypoints, Rng& rng, int64_t hidden = 0);
  Var operator()(const Var& features) const;  // [B, C, H, W] → [B, K, 2]
  int64_t keypoints() const { return keypoints_; }

 private:
  int64_t keypoints_;
  std::unique_ptr<nn::Conv2d> adapter_;  // the 3×3 conv with `hidden` > 0 ("adapter.weight", ".bias")
  nn::Conv2d conv_;                      // its "weight" and "bias" are this module's own
};

// One camera's keypoints as transformer tokens: each (u, v) with the camera's index, projected
// by `proj` (a Linear from 3) → [B, K, d]. ACT and the VLA share it.
Var KeypointTokens(const SpatialKeypoints& keypoints, const nn::Linear& proj, const Tensor& features, int camera);

}  // namespace g2p::learners
