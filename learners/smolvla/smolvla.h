// The SmolVLA-like learner (LeRobot's policies/smolvla at a CPU scale, trained from scratch: no
// pre-trained VLM exists here): configuration by key, the word vocabulary of its instructions,
// affordance tokens in the prefix for the Scratch and Ours methods, flow-matching training with
// AdamW and a warm-up cosine schedule, and the per-rollout policy: every n_action_steps it
// integrates a chunk from noise in num_steps Euler steps over the prefix's cached keys/values.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "learners/policy/learner.h"
#include "learners/policy/method.h"
#include "learners/policy/observation.h"
#include "learners/policy/optimiser_config.h"
#include "learners/policy/policy_learner.h"
#include "learners/policy/pose_targets.h"
#include "learners/policy/training_streams.h"
#include "learners/smolvla/vla_model.h"
#include "learners/smolvla/vocabulary.h"

namespace g2p::smolvla {

struct SmolVlaConfig {
  // Policy: SmolVLA's chunk of 50 and 10 Euler steps; n_action_steps is the original's 50 cut
  // to 10 here, as ACT's (re-planning every half second at 20 Hz), and an inference-time key.
  int64_t chunk = 50, n_action_steps = 10, num_steps = 10;
  double noise_scale = 1;  // the standard deviation of the noise a chunk is integrated from (SmolVLA: 1)
  // Model at a CPU scale (SmolVLM2's 960-wide, 16-layer text model cut to 128 × 4).
  int64_t width = 128, heads = 4, layers = 4, self_attn_every_n = 2, keypoints = 16;
  double expert_width = 0.75;
  int64_t max_state_dim = 32, max_action_dim = 32;
  double min_period = 4e-3, max_period = 4.0;
  bool pose_targets = true;  // as ACT's (learners/policy/pose_targets.h)
  std::string vocabulary;    // set from the training instructions
  // Training (SmolVLA's AdamW preset: lr 1e-4, betas 0.9/0.95, weight decay 1e-10, clip 10).
  learners::OptimiserConfig optimiser{.steps = 3000,
                                      .batch = 32,
                                      .warmup = 300,
                                      .save_every = 500,
                                      .lr = 1e-4,
                                      .weight_decay = 1e-10,
                                      .beta1 = 0.9,
                                      .beta2 = 0.95,
                                      .grad_clip = 10.0};
  learners::AffordanceMethod method;
  learners::TrainingStreams streams;  // the random streams of each training step
  learners::ObservationConfig observation;

  void Register(ConfigSchema& s);
  void Validate() const;  // throws naming the key, its value and the constraint
};

class SmolVlaLearner final : public learners::PolicyLearner {
 public:
  SmolVlaLearner();
  std::string name() const override { return "smolvla"; }
  void Train(const learners::TrainSet& data, const learners::TrainOptions& options) override;
  std::unique_ptr<learners::Policy> NewPolicy(uint64_t seed) const override;

  const SmolVlaConfig& settings() const { return config_; }
  learners::OptimiserConfig* optimiser() override { return &config_.optimiser; }
  learners::AffordanceMethod* method() override { return &config_.method; }
  learners::PoseTargets pose_targets() const { return pose_reference_->targets(); }
  VlaModel& model() { return *model_; }
  // The frame's prefix batch (one sample).
  VlaBatch Observe(const learners::Frame& frame) const;
  // One chunk of unnormalised actions integrated from the noise of `rng`; the readout if asked.
  std::vector<Action> PredictChunk(const learners::Frame& frame, Rng& rng, Tensor* peaks = nullptr,
                                   Tensor* subgoal = nullptr) const;

 protected:
  void ValidateConfig() const override { config_.Validate(); }

 private:
  void Build(uint64_t seed) override;
  SmolVlaConfig config_;
  Vocabulary vocabulary_;
  std::unique_ptr<VlaModel> model_;
};

}  // namespace g2p::smolvla
