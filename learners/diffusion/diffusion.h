// The Diffusion Policy learner (Chi et al. 2023; real-stanford/diffusion_policy's
// DiffusionUnetHybridImagePolicy at a CPU width): configuration by key, the observation history,
// affordance injection into the FiLM conditioning for the Scratch and Ours methods, ε-prediction
// training with AdamW, a warm-up cosine schedule and an EMA of the weights (the EMA acts), and
// the per-rollout policy: every n_action_steps it samples an action sequence by DDIM (or DDPM)
// from noise and executes it from the current step.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "learners/diffusion/diffusion_model.h"
#include "learners/diffusion/noise_schedule.h"
#include "learners/policy/learner.h"
#include "learners/policy/method.h"
#include "learners/policy/observation.h"
#include "learners/policy/optimiser_config.h"
#include "learners/policy/policy_learner.h"
#include "learners/policy/pose_targets.h"
#include "learners/policy/training_streams.h"

namespace g2p::diffusion {

// Min-SNR-γ weights [B, 1, 1] of the timesteps t[b]: min(SNR, γ) / SNR, SNR = ᾱ / (1 − ᾱ).
Tensor MinSnrWeights(const NoiseSchedule& schedule, const std::vector<int64_t>& t, double gamma);
// The ε loss: the mean of (predicted − noise)², each sample's error times its weight [B, 1, 1]
// when weights are given.
Var NoiseLoss(const Var& predicted, const Tensor& noise, const Tensor& weights = Tensor());

struct DiffusionConfig {
  // Policy (the original's DDIM image config: horizon 16, 2 observation steps, 8 actions executed).
  int64_t horizon = 16, n_obs_steps = 2, n_action_steps = 8;
  std::vector<int64_t> down_dims = {64, 128, 256};  // the original's 256/512/1024, at a CPU scale
  int64_t step_embed_dim = 128, kernel = 5, groups = 8, keypoints = 16, obs_feature_dim = 64, grid_pool = 4;
  // The original crops each training image at random (84 → 76 pixels); ours shifts each frame's
  // cached feature maps by up to this many backbone cells instead (learners/policy/feature_shift.h).
  int64_t feature_shift = 0;
  int64_t train_timesteps = 100, inference_steps = 8;
  std::string sampler = "ddim";  // or ddpm (all train_timesteps steps)
  bool pose_targets = true;      // as ACT's (learners/policy/pose_targets.h)
  // Training (the original's AdamW, cosine schedule with warm-up, EMA power 0.75). The length,
  // rate and warm-up are the ones that met the behaviour-cloning floor on validation seeds
  // (results/floors): 16000 steps of batch 64 at 3e-4, about 32 minutes on 2 cores.
  learners::OptimiserConfig optimiser{.steps = 16000,
                                      .batch = 64,
                                      .warmup = 250,
                                      .save_every = 500,
                                      .lr = 3e-4,
                                      .weight_decay = 1e-6,
                                      .beta1 = 0.95,
                                      .beta2 = 0.999,
                                      .grad_clip = 0.0};  // no clipping, as the original
  bool ema = true;
  double ema_power = 0.75;
  // The privileged diagnostic, as ACT's: the simulator's state (object poses) replaces both
  // cameras, to tell what perception costs from what the policy itself cannot do.
  bool privileged_state = false;
  // Beyond the original: an auxiliary loss, at this weight, that asks the cameras' features of the
  // current frame to predict the simulator's state (robomimic's `states`) through a linear head.
  // The state is a training label only: the policy still acts on its observations alone.
  double aux_state_weight = 0.0;
  // Beyond the original: Min-SNR-γ loss weighting (Hang et al. 2023), each sample's ε error
  // weighted by min(SNR_t, γ) / SNR_t, which gives the noisier timesteps, where a sequence's
  // course is decided, more of the gradient; 0 is the original's uniform weighting.
  double min_snr_gamma = 0.0;
  int64_t state_dim = 0;              // set from the demos when training with privileged_state or aux_state_weight
  learners::AffordanceMethod method;  // target_only, scratch or ours, and the readout's switches
  learners::TrainingStreams streams;  // the random streams of each training step
  // The learned scene backbone: with the embedded one the policy's hand barely follows where the
  // object stands (results/floors/diffusion_validation).
  learners::ObservationConfig observation{.backbone = "learned"};

  void Register(ConfigSchema& s);
  void Validate() const;  // throws naming the key, its value and the constraint
  // Training reads the demos' simulator states: the privileged input or the auxiliary target.
  bool uses_state() const { return privileged_state || aux_state_weight > 0.0; }
};

class DiffusionLearner final : public learners::PolicyLearner {
 public:
  DiffusionLearner();
  std::string name() const override { return "diffusion"; }
  void Train(const learners::TrainSet& data, const learners::TrainOptions& options) override;
  std::unique_ptr<learners::Policy> NewPolicy(uint64_t seed) const override;
  // The policies that need a new sequence at this step sample it in one batch.
  std::vector<Action> ActTogether(const std::vector<learners::Policy*>& policies,
                                  const std::vector<learners::Frame>& frames) const override;
  bool privileged() const override { return config_.privileged_state; }

  const DiffusionConfig& settings() const { return config_; }
  learners::OptimiserConfig* optimiser() override { return &config_.optimiser; }
  learners::AffordanceMethod* method() override { return &config_.method; }
  learners::PoseTargets pose_targets() const { return pose_reference_->targets(); }
  // The horizon's unnormalised actions [H] sampled for the last n_obs_steps frames (oldest
  // first) from the noise of `rng`; the readout for drawing if asked.
  std::vector<Action> PredictSequence(const std::vector<learners::Frame>& frames, Rng& rng, Tensor* peaks = nullptr,
                                      Tensor* subgoal = nullptr) const;
  // Several at once: histories[b] from the noise of rngs[b], one batched sampling for all; each as
  // PredictSequence gives it alone, up to the rounding of batched products. readouts: one each.
  std::vector<std::vector<Action>> PredictSequences(const std::vector<std::vector<learners::Frame>>& histories,
                                                    const std::vector<Rng*>& rngs,
                                                    std::vector<learners::Readout>* readouts = nullptr) const;

 protected:
  void ValidateConfig() const override { config_.Validate(); }

 private:
  void Build(uint64_t seed) override;
  DiffusionShape Shape() const;
  // The sequences of histories[b] from rngs[b] in one batch; the readout's tensors [B, …] if asked.
  std::vector<std::vector<Action>> Predict(const std::vector<std::vector<learners::Frame>>& histories,
                                           const std::vector<Rng*>& rngs, Tensor* peaks, Tensor* subgoal) const;
  // The privileged diagnostic's observation: the histories' states, normalised; throws if a frame has none.
  DiffusionBatch StateBatch(const std::vector<std::vector<learners::Frame>>& histories) const;
  DiffusionConfig config_;
  std::unique_ptr<NoiseSchedule> schedule_;
  std::unique_ptr<DiffusionModel> model_;  // the weights that act: the EMA's when ema is on
  // state_norm_ (PolicyLearner): the privileged diagnostic's or the auxiliary loss's.
};

}  // namespace g2p::diffusion
