#include "learners/diffusion/diffusion_model.h"

#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/diffusion/noise_schedule.h"
#include "learners/policy/observation.h"

namespace g2p::diffusion {

int64_t DiffusionShape::ObsDim() const {
  return (state_dim > 0 ? state_dim : 2 * obs_feature_dim) + learners::kProprioDim;
}

int64_t DiffusionShape::CameraInputs() const {
  const int64_t side = grid_pool > 0 ? kFeatureGrid / grid_pool : 0;
  return 2 * keypoints + channels + side * side * channels;
}

int64_t DiffusionShape::ConditioningDim() const {
  return n_obs_steps * ObsDim() + (affordance ? injection.conditioning_dim() : 0);
}

DiffusionModel::DiffusionModel(const DiffusionShape& s, Rng& rng) : shape_(s) {
  const char* names[2] = {"policy", "wrist"};
  for (int c = 0; c < (s.state_dim > 0 ? 0 : 2); ++c) {
    keypoints_[c] = std::make_unique<learners::SpatialKeypoints>(s.channels, s.keypoints, rng);
    camera_proj_[c] = std::make_unique<nn::Linear>(s.CameraInputs(), s.obs_feature_dim, rng);
    obs_encoder_.Adopt(std::string(names[c]) + "_keypoints", keypoints_[c].get());
    obs_encoder_.Adopt(std::string(names[c]) + "_proj", camera_proj_[c].get());
  }
  RegisterModule("obs_encoder", &obs_encoder_);
  if (s.affordance) {
    injection_ = std::make_unique<affordance::AffordanceInjection>(s.channels, s.injection, rng);
    RegisterModule("affordance", injection_.get());
  }
  if (s.aux_state_dim > 0) {
    G2P_CHECK(s.state_dim == 0, "the auxiliary state head needs the cameras' path");
    aux_state_ = std::make_unique<nn::Linear>(2 * s.obs_feature_dim, s.aux_state_dim, rng);
    RegisterModule("aux_state", aux_state_.get());
  }
  UnetShape u = s.unet;
  u.global_cond_dim = s.ConditioningDim();
  unet_ = std::make_unique<ConditionalUnet1D>(u, rng);
  RegisterModule("model", unet_.get());  // the original policy's name for its UNet
}

Var DiffusionModel::Camera(const Tensor& features, int camera) const {
  const int64_t n = features.size(0);
  const Var f(features);
  const Var kp = Reshape((*keypoints_[camera])(f), {n, 2 * shape_.keypoints});
  std::vector<Var> parts = {kp, GlobalAvgPool(f)};
  if (shape_.grid_pool > 0) {
    const Var grid = AvgPool2d(f, static_cast<int>(shape_.grid_pool), static_cast<int>(shape_.grid_pool));
    parts.push_back(Reshape(grid, {n, grid.value().numel() / n}));
  }
  return (*camera_proj_[camera])(Concat(parts, 1));
}

Var DiffusionModel::Conditioning(const DiffusionBatch& b, Var* peaks, Var* subgoal, Var* current_cameras) const {
  const int64_t n = b.proprio.size(0), steps = shape_.n_obs_steps, d = shape_.obs_feature_dim;
  G2P_CHECK(b.proprio.size(1) == steps * learners::kProprioDim, ToString(b.proprio.shape()), steps);
  std::vector<Var> seen;  // per frame: the cameras' features, or the privileged state
  if (shape_.state_dim > 0) {
    G2P_CHECK(b.state.defined() && b.state.size(0) == n && b.state.size(1) == steps * shape_.state_dim,
              b.state.defined() ? ToString(b.state.shape()) : "none", steps, shape_.state_dim);
    seen.push_back(Constant(b.state.Reshape({n, steps, shape_.state_dim})));
  } else {
    G2P_CHECK(b.policy_features.size(0) == n * steps, ToString(b.policy_features.shape()), n, steps);
    seen.push_back(Reshape(Camera(b.policy_features, 0), {n, steps, d}));
    seen.push_back(Reshape(Camera(b.wrist_features, 1), {n, steps, d}));
  }
  if (current_cameras) {
    G2P_CHECK(shape_.state_dim == 0, "the privileged diagnostic has no camera features");
    const Var cameras = Concat(std::vector<Var>{seen[0], seen[1]}, 2);  // [B, steps, 2·D]
    *current_cameras = Reshape(Slice(cameras, 1, steps - 1, steps), {n, 2 * d});
  }
  seen.push_back(Constant(b.proprio.Reshape({n, steps, learners::kProprioDim})));
  const Var per_step = Concat(seen, 2);
  std::vector<Var> parts = {Reshape(per_step, {n, steps * shape_.ObsDim()})};
  if (injection_) {
    parts.push_back(injection_->Conditioning(Var(b.current_features), peaks, subgoal));
  }
  return parts.size() == 1 ? parts[0] : Concat(parts, 1);
}

Var DiffusionModel::PredictState(const Var& current_cameras) const {
  G2P_CHECK(aux_state_ != nullptr, "Diffusion Policy: the model has no auxiliary state head");
  return (*aux_state_)(current_cameras);
}

Tensor SampleSequence(const DiffusionModel& model, const NoiseSchedule& schedule, const Var& c, const SamplerSpec& spec,
                      Rng& rng) {
  return SampleSequences(model, schedule, c, spec, {&rng});
}

Tensor SampleSequences(const DiffusionModel& model, const NoiseSchedule& schedule, const Var& c,
                       const SamplerSpec& spec, const std::vector<Rng*>& rows) {
  NoGradGuard no_grad;
  const int64_t b = static_cast<int64_t>(rows.size());
  G2P_CHECK(b > 0 && (!c.defined() || c.size(0) == b), b, c.defined() ? ToString(c.shape()) : "none");
  Tensor x = Tensor::Empty({b, spec.horizon, kActionDim});
  FillNormalRows(x, rows);
  // The observation's part of every FiLM vector once; ε̂ as a contiguous tensor (the UNet's
  // output is a transposed view).
  const BoundConditioning bound = model.Bind(c);
  const auto epsilon = [&](int64_t step) {
    return model.PredictNoise(Var(x), step, bound).value().Contiguous();
  };
  if (spec.sampler == "ddim") {
    const int64_t stride = schedule.train_steps() / spec.inference_steps;
    for (int64_t step : schedule.DdimTimesteps(spec.inference_steps))
      x = schedule.DdimStep(epsilon(step), step, stride, x);
  } else {
    for (int64_t step = schedule.train_steps() - 1; step >= 0; --step)
      x = schedule.DdpmStep(epsilon(step), step, x, rows);
  }
  return x;
}

}  // namespace g2p::diffusion
