// The ACT learner: configuration by key, the observation pipeline, affordance injection for the
// Scratch and Ours methods, joint fine-tuning, resumable training, and the per-rollout policy
// (a chunk queue, or temporal ensembling with weights exp(−m·i)).
#pragma once

#include <memory>
#include <string>

#include "learners/act/act_model.h"
#include "learners/policy/learner.h"
#include "learners/policy/method.h"
#include "learners/policy/optimiser_config.h"
#include "learners/policy/policy_learner.h"
#include "learners/policy/pose_targets.h"
#include "learners/policy/training_streams.h"

namespace g2p::act {

struct ActConfig {
  // Policy (LeRobot's configuration_act.py, scaled to a CPU).
  int64_t chunk = 20, n_action_steps = 10;
  bool temporal_ensemble = false;
  double ensemble_m = 0.01;
  // Predict where each action sends the hand (position and orientation) rather than the Δ, and
  // command the Δ to it when executed (learners/policy/pose_targets.h).
  bool pose_targets = true;
  int64_t d_model = 128, heads = 8, feedforward = 512, encoder_layers = 4, decoder_layers = 1, vae_layers = 2,
          latent = 32, keypoints = 16;
  double dropout = 0.1, kl_weight = 10.0;
  // Training.
  learners::OptimiserConfig optimiser{.steps = 2000,
                                      .batch = 32,
                                      .warmup = 100,
                                      .save_every = 500,
                                      .lr = 2e-4,
                                      .weight_decay = 1e-4,
                                      .grad_clip = 10.0};
  learners::AffordanceMethod method;  // target_only, scratch or ours, and the readout's switches
  learners::TrainingStreams streams;  // the random streams of each training step
  learners::ObservationConfig observation;
  // Diagnostics: observe the simulator's state (object poses, …) instead of the images, to tell
  // perception from behaviour cloning. Not a policy a robot could run.
  bool privileged_state = false;
  int64_t state_dim = 0;  // set from the demos when training with privileged_state

  void Register(ConfigSchema& s);
  void Validate() const;  // throws naming the key, its value and the constraint
};

class ActLearner final : public learners::PolicyLearner {
 public:
  ActLearner();
  std::string name() const override { return "act"; }
  void Train(const learners::TrainSet& data, const learners::TrainOptions& options) override;
  std::unique_ptr<learners::Policy> NewPolicy(uint64_t seed) const override;
  bool privileged() const override { return config_.privileged_state; }

  // For the policy and tests.
  const ActConfig& settings() const { return config_; }
  learners::OptimiserConfig* optimiser() override { return &config_.optimiser; }
  learners::AffordanceMethod* method() override { return &config_.method; }
  // How predicted actions become commands (only with pose_targets).
  learners::PoseTargets pose_targets() const { return pose_reference_->targets(); }
  ActModel& model() { return *model_; }
  // One chunk [H] of unnormalised actions for a frame (z = 0); the readout for drawing if asked.
  std::vector<Action> PredictChunk(const learners::Frame& frame, Tensor* peaks = nullptr,
                                   Tensor* subgoal = nullptr) const;

 protected:
  void ValidateConfig() const override { config_.Validate(); }

 private:
  void Build(uint64_t seed) override;  // the encoder, the model and the normalisers, from config_
  ActConfig config_;
  std::unique_ptr<ActModel> model_;
};

}  // namespace g2p::act
