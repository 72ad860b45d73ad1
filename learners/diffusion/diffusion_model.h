// Diffusion Policy's network (Chi et al. 2023, the CNN-based variant with observations as global
// conditioning), over our frozen backbone:
//   per camera and observation step: learned spatial-softmax keypoints, the mean of the backbone
//   features and their pooled grid (4×4 by default) → Linear → obs_feature_dim (robomimic's image
//   encoder ends in keypoints and a Linear the same way; the grid says what is where, which
//   keypoints alone left unsaid: see docs/learners.md);
//   c_obs = [camera features, proprio] of the n_obs_steps frames, concatenated;
//   c = [c_obs, u₁, v₁, s₁, …, u_K, v_K, s_K, δ] with the affordance readout of the current frame
//   (Scratch, Ours), the paper's FiLM injection;
//   the conditional UNet predicts the noise ε of a noisy action sequence given c and the step.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "learners/affordance/injection.h"
#include "learners/diffusion/unet1d.h"
#include "learners/policy/keypoints.h"

namespace g2p::diffusion {

struct DiffusionShape {
  int64_t channels = 40, n_obs_steps = 2, keypoints = 16, obs_feature_dim = 64;
  int64_t grid_pool = 4;  // backbone cells per grid token side (0: no grid)
  int64_t state_dim = 0;  // > 0: the privileged diagnostic, S state values per frame instead of the cameras
  int64_t aux_state_dim = 0;  // > 0: a linear head from the current frame's camera features to S state values
  int64_t CameraInputs() const;
  UnetShape unet;  // its global_cond_dim is set from the rest
  bool affordance = false;
  affordance::InjectionConfig injection;
  int64_t ObsDim() const;  // per observation step
  int64_t ConditioningDim() const;
};

// One batch, normalised. B samples of n_obs_steps frames each, frame-major within a sample.
struct DiffusionBatch {
  Tensor policy_features, wrist_features;  // [B·n_obs, C, 16, 16]
  Tensor proprio;                          // [B, n_obs·18]
  Tensor current_features;                 // [B, C, 16, 16]: the last frame's (affordance)
  Tensor state;  // [B, n_obs·S], normalised: the privileged diagnostic's input, or the auxiliary loss's target
};

class DiffusionModel final : public Module {
 public:
  DiffusionModel(const DiffusionShape& shape, Rng& rng);
  // c [B, ConditioningDim()]; the readout it holds through peaks [B, K, 3] and subgoal [B, 9]
  // when asked (the affordance branch only); the current frame's camera features [B, 2·D] when
  // asked (the cameras' path only).
  Var Conditioning(const DiffusionBatch& batch, Var* peaks = nullptr, Var* subgoal = nullptr,
                   Var* current_cameras = nullptr) const;
  // The auxiliary head's normalised state [B, S] from the current frame's camera features.
  Var PredictState(const Var& current_cameras) const;
  // ε̂ for noisy actions [B, H, 7] at one diffusion step per row.
  Var PredictNoise(const Var& noisy, const std::vector<int64_t>& timesteps, const Var& conditioning) const {
    return (*unet_)(noisy, timesteps, conditioning);
  }
  // One sample's ε̂ with the conditioning bound once (inference: see ConditionalUnet1D::Bind).
  BoundConditioning Bind(const Var& conditioning) const { return unet_->Bind(conditioning); }
  Var PredictNoise(const Var& noisy, int64_t timestep, const BoundConditioning& bound) const {
    return (*unet_)(noisy, timestep, bound);
  }
  affordance::AffordanceInjection* injection() { return injection_.get(); }
  const DiffusionShape& shape() const { return shape_; }

 private:
  Var Camera(const Tensor& features, int camera) const;  // [B·n_obs, obs_feature_dim]
  DiffusionShape shape_;
  std::unique_ptr<learners::SpatialKeypoints> keypoints_[2];
  std::unique_ptr<nn::Linear> camera_proj_[2];
  std::unique_ptr<affordance::AffordanceInjection> injection_;
  std::unique_ptr<nn::Linear> aux_state_;
  std::unique_ptr<ConditionalUnet1D> unet_;
  Container obs_encoder_;
};

class NoiseSchedule;

struct SamplerSpec {
  std::string sampler = "ddim";  // or "ddpm": every training step
  int64_t inference_steps = 8, horizon = 16;
};

// A normalised action sequence [1, H, 7]: noise from rng, denoised by the model's ε̂ under the
// conditioning c [1, ConditioningDim()] (computed once, shared by every step).
Tensor SampleSequence(const DiffusionModel& model, const NoiseSchedule& schedule, const Var& c, const SamplerSpec& spec,
                      Rng& rng);
// B sequences [B, H, 7] in one batch under c [B, ConditioningDim()], row b's noise from rows[b]:
// each row as SampleSequence makes it alone with that rng, up to the rounding of batched products.
Tensor SampleSequences(const DiffusionModel& model, const NoiseSchedule& schedule, const Var& c,
                       const SamplerSpec& spec, const std::vector<Rng*>& rows);

}  // namespace g2p::diffusion
