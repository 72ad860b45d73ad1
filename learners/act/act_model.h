// ACT (Zhao et al. 2023, "Action Chunking with Transformers"), as LeRobot's modeling_act.py
// builds it, at a CPU width:
//   CVAE encoder (training only) over [CLS, proprio, action chunk] → μ, log σ² of a 32-D latent;
//   transformer encoder over [latent, proprio, image tokens, affordance tokens] with learned
//   position embeddings; one decoder layer with learned queries (one per chunk step) → the chunk.
// Loss: L1 over the (unpadded) chunk + kl_weight · KL(q(z | a, s) ‖ N(0, I)); z = 0 at inference.
#pragma once

#include <memory>
#include <vector>

#include "core/nn/transformer.h"
#include "learners/affordance/injection.h"
#include "learners/policy/keypoints.h"
#include "learners/policy/observation.h"

namespace g2p::act {

struct ActShape {
  int64_t channels = 40, image_tokens = 32, chunk = 20;
  int64_t d_model = 128, heads = 8, feedforward = 512, encoder_layers = 4, decoder_layers = 1, vae_layers = 2,
          latent = 32;
  double dropout = 0.1;
  // Learned keypoints per camera (robomimic's spatial softmax on the 16×16 feature map): a 1×1
  // conv to K maps, soft-argmax of each → K (x, y) tokens per camera. They localise below a
  // pooled token's 32-pixel cell, which the grasps need. 0: pooled tokens only.
  int64_t keypoints = 16;
  // The privileged diagnostic: one token of the simulator's state (S values) instead of images.
  int64_t state_dim = 0;
  bool affordance = false;  // the injection branch exists (Scratch, Ours)
  affordance::InjectionConfig injection;
};

// One batch, everything normalised. [B, …] throughout.
struct ActBatch {
  Tensor tokens;            // [B, T, C] image tokens (both cameras)
  Tensor proprio;           // [B, 15]
  Tensor policy_features;   // [B, C, 16, 16] (affordance or keypoints)
  Tensor wrist_features;    // [B, C, 16, 16] (keypoints)
  Tensor state;             // [B, S] (the privileged diagnostic)
  Tensor actions;           // [B, H, 7] (training only)
  Tensor action_pad;        // [B, H] 1 where the chunk runs past the demo's end
};

struct ActOutput {
  Var actions;   // [B, H, 7]
  Var mu, logvar;  // [B, latent] (training only)
  Var peaks, subgoal;  // the injected readout [B, K, 3] and δ [B, 9] (affordance branch only)
};

class ActModel final : public Module {
 public:
  ActModel(const ActShape& shape, Rng& rng);
  // training: the CVAE encoder samples z from `noise` [B, latent] ~ N(0, 1); otherwise z = 0.
  ActOutput operator()(const ActBatch& batch, const Tensor& noise, Rng& dropout_rng) const;
  affordance::AffordanceInjection* injection() { return injection_.get(); }
  const ActShape& shape() const { return shape_; }

 private:
  Var Latent(const ActBatch& b, const Tensor& noise, Rng& dropout_rng, Var* mu, Var* logvar) const;
  ActShape shape_;
  std::vector<std::unique_ptr<nn::TransformerEncoderLayer>> vae_layers_, encoder_layers_;
  std::vector<std::unique_ptr<nn::TransformerDecoderLayer>> decoder_layers_;
  Container vae_container_, encoder_container_, decoder_container_;
  Var vae_cls_, vae_pos_, encoder_pos_, decoder_queries_;
  nn::Linear vae_state_proj_, vae_action_proj_, vae_latent_out_;
  nn::Linear state_proj_, latent_proj_, image_proj_, action_head_;
  std::unique_ptr<learners::SpatialKeypoints> keypoints_[2];  // policy camera, wrist camera
  std::unique_ptr<nn::Linear> keypoint_proj_, state_token_proj_;
  Var Keypoints(const Tensor& features, int camera) const;  // [B, K, d]
  std::unique_ptr<nn::Linear> affordance_proj_;
  std::unique_ptr<affordance::AffordanceInjection> injection_;
};

// L1 over unpadded chunk entries + kl_weight · KL, and its parts.
struct ActLoss {
  Var total, l1, kl;
};
ActLoss ActLossOf(const ActOutput& out, const ActBatch& batch, double kl_weight);

}  // namespace g2p::act
