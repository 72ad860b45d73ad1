// The SmolVLA-like network (LeRobot's policies/smolvla: VLAFlowMatching over
// SmolVLMWithExpertModel), at a CPU scale and trained from scratch:
//   prefix  image tokens (the frozen backbone's pooled grid and learned keypoints of both
//           cameras, projected to the prefix width), the instruction's word embeddings, one
//           state token from proprio, and the affordance tokens a_1 … a_K, a_sg; run through the
//           "VLM" layers (LLaMA blocks: RMS norm, rotary positions, SwiGLU), block-causal as
//           SmolVLA's: image+language attend among themselves, the state block sees them too.
//   expert  a narrower stack (expert_width × the prefix width) over the noisy action chunk fused
//           with a sinusoidal time embedding; its layers alternate joint attention over the
//           prefix's keys/values and its own (causal among actions, every
//           self_attn_every_n-th layer) and cross-attention to the prefix's keys/values
//           re-projected by the expert (the others).
// The prefix never attends to the actions, so its keys/values are computed once (Prefix) and
// every flow-matching step reuses them (Velocity): training runs the two once, sampling runs
// Prefix once and Velocity `steps` times.
#pragma once

#include <memory>
#include <vector>

#include "core/autodiff/ops.h"
#include "core/nn/layers.h"
#include "learners/affordance/injection.h"
#include "learners/policy/keypoints.h"
#include "learners/policy/observation.h"

namespace g2p::smolvla {

struct VlaShape {
  int64_t channels = 40, image_tokens = 32, keypoints = 16, vocabulary = 2;
  int64_t width = 128, heads = 4, layers = 4, self_attn_every_n = 2;
  double expert_width = 0.75;
  int64_t chunk = 50, state_dim = 32, action_dim = 32;  // padded, as SmolVLA's max_state/action_dim
  double min_period = 4e-3, max_period = 4.0;           // the time embedding's periods
  bool affordance = false;
  affordance::InjectionConfig injection;
  int64_t expert_hidden() const { return static_cast<int64_t>(static_cast<double>(width) * expert_width); }
};

// LLaMA's feed-forward width for a hidden size (SmolVLA's get_intermediate_size).
int64_t IntermediateSize(int64_t hidden, int64_t multiplier = 4, int64_t multiple_of = 256);

// One batch, normalised; [B, …].
struct VlaBatch {
  Tensor tokens;                            // [B, T, C] pooled image tokens of both cameras
  Tensor policy_features, wrist_features;   // [B, C, 16, 16] (keypoints, affordance)
  std::vector<std::vector<int64_t>> words;  // per sample, the instruction's ids (unpadded)
  Tensor state;                             // [B, state_dim] normalised proprio, zero-padded
};

// What the flow-matching steps share: every layer's keys and values of the prefix (joint layers:
// the prefix stack's, after rotary positions; cross layers: the expert's projections of them),
// which prefix tokens are real (not language padding), and the readout injected.
struct VlaPrefix {
  std::vector<Var> keys, values;  // per layer, [B, P, heads·head_dim]
  std::vector<int64_t> valid;     // per sample: real prefix tokens (the actions' first position)
  Tensor pad;                     // [B, P]: 1 real, 0 padding
  // The actions' attention masks and rotary angles (joint layers: after the real prefix; cross
  // layers: from 0), computed once for every step.
  Tensor joint_mask, cross_mask;
  RopeTable<float> joint_rope, cross_rope;
  Var peaks, subgoal;             // the affordance readout (branch only)
};

class LlamaLayer;

class VlaModel final : public Module {
 public:
  VlaModel(const VlaShape& shape, Rng& rng);
  ~VlaModel() override;
  VlaPrefix Prefix(const VlaBatch& batch) const;
  // The velocity field at x_t [B, chunk, action_dim] and flow time t (per sample, in [0, 1]).
  Var Velocity(const VlaPrefix& prefix, const Var& x_t, const std::vector<double>& t) const;
  // Euler integration from noise [B, chunk, action_dim] at t = 1 to t = 0 in `steps` steps;
  // cache = false recomputes the prefix at every step (for measuring what the cache saves).
  Tensor Sample(const VlaBatch& batch, const Tensor& noise, int64_t steps, bool cache = true,
                VlaPrefix* prefix_out = nullptr) const;
  affordance::AffordanceInjection* injection() { return injection_.get(); }
  const VlaShape& shape() const { return shape_; }

 private:
  Var Embed(const VlaBatch& b, Tensor* pad, std::vector<int64_t>* att, VlaPrefix* prefix) const;
  Var Keypoints(const Tensor& features, int camera) const;
  Var Suffix(const Var& x_t, const std::vector<double>& t) const;
  bool Joint(int64_t layer) const { return layer % shape_.self_attn_every_n == 0; }
  VlaShape shape_;
  std::vector<std::unique_ptr<LlamaLayer>> vlm_layers_, expert_layers_;
  Container vlm_container_, expert_container_;
  nn::Embedding embed_tokens_;
  nn::Linear image_proj_, state_proj_, action_in_proj_, action_out_proj_, action_time_mlp_in_, action_time_mlp_out_;
  Var image_pos_, expert_norm_;
  std::unique_ptr<learners::SpatialKeypoints> keypoints_[2];
  std::unique_ptr<nn::Linear> keypoint_proj_, affordance_proj_;
  std::unique_ptr<affordance::AffordanceInjection> injection_;
};

// t ~ Beta(1.5, 1) · 0.999 + 0.001 (SmolVLA's sample_time) from a uniform u: Beta(α, 1) has CDF
// x^α, so x = u^(1/α).
double FlowTime(double u);

// The flow-matching loss: MSE between the target velocity ε − a and v over the real action
// dimensions (the first `real_dims`) of the chunk steps inside the demo (pad [B, chunk]: 1 past
// its end).
Var FlowMatchingLoss(const Var& v, const Tensor& target, const Tensor& pad, int64_t real_dims);

}  // namespace g2p::smolvla
