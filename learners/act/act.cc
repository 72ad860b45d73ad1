// The ACT learner: configuration, training, checkpoints and the rollout policy.
#include "learners/act/act.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include "core/autodiff/ops.h"
#include "core/io/safetensors.h"
#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/policy/action_queue.h"
#include "learners/policy/demo_rows.h"
#include "learners/policy/training_loop.h"

namespace g2p::act {
namespace {
using learners::kProprioDim;
}  // namespace

void ActConfig::Register(ConfigSchema& s) {
  s.Add("chunk", &chunk, "actions predicted per step (the chunk, 20 Hz steps)");
  s.Add("n_action_steps", &n_action_steps, "actions of each chunk executed before predicting again");
  s.Add("temporal_ensemble", &temporal_ensemble, "average overlapping chunks with weights exp(-m·i) every step");
  s.Add("ensemble_m", &ensemble_m, "the temporal-ensembling m");
  s.Add("pose_targets", &pose_targets,
        "predict where each action sends the hand (position, orientation) and command the Δ to it when executed");
  s.Add("d_model", &d_model, "transformer width");
  s.Add("heads", &heads, "attention heads");
  s.Add("feedforward", &feedforward, "feed-forward width");
  s.Add("encoder_layers", &encoder_layers, "transformer encoder layers");
  s.Add("decoder_layers", &decoder_layers, "transformer decoder layers (the original's effective 1)");
  s.Add("vae_layers", &vae_layers, "CVAE encoder layers");
  s.Add("latent", &latent, "CVAE latent size");
  s.Add("keypoints", &keypoints, "learned spatial-softmax keypoint tokens per camera (0: pooled tokens only)");
  s.Add("dropout", &dropout, "dropout in the transformer layers");
  s.Add("kl_weight", &kl_weight, "weight of the KL term");
  optimiser.Register(s, /*betas_omitted=*/true);  // ACT's runs were stored before it had them
  method.Register(s);
  streams.Register(s);
  s.Add("privileged_state", &privileged_state,
        "diagnostic: observe the simulator's state (object poses) instead of images (target_only only)");
  s.Add("state_dim", &state_dim, "size of the privileged state (set from the demos when training)");
  observation.Register(s);
  s.MarkInference({"n_action_steps", "temporal_ensemble", "ensemble_m"});
}

void ActConfig::Validate() const {
  const auto positive = [](const char* key, int64_t v) {
    if (v <= 0) G2P_FAIL("act key '", key, "' must be positive, got ", v);
  };
  positive("chunk", chunk);
  positive("d_model", d_model);
  if (n_action_steps < 1 || n_action_steps > chunk)
    G2P_FAIL("act key 'n_action_steps' must be in [1, chunk = ", chunk, "], got ", n_action_steps);
  if (d_model % heads != 0) G2P_FAIL("act key 'd_model' (", d_model, ") must be a multiple of 'heads' (", heads, ")");
  method.Validate("act");
  streams.Validate("act");
  if (privileged_state && method.has_branch())
    G2P_FAIL("act key 'privileged_state' is a diagnostic of target_only, not of method '", method.name, "'");
}

ActLearner::ActLearner() : PolicyLearner("act", "ACT") {
  config_.Register(schema_);
}

void ActLearner::Build(uint64_t seed) {
  config_.Validate();
  encoder_ = std::make_unique<learners::ObservationEncoder>(config_.observation);
  ActShape s;
  s.channels = encoder_->channels();
  s.image_tokens = encoder_->tokens();
  s.chunk = config_.chunk;
  s.d_model = config_.d_model;
  s.heads = config_.heads;
  s.feedforward = config_.feedforward;
  s.encoder_layers = config_.encoder_layers;
  s.decoder_layers = config_.decoder_layers;
  s.vae_layers = config_.vae_layers;
  s.latent = config_.latent;
  s.keypoints = config_.privileged_state ? 0 : config_.keypoints;
  s.state_dim = config_.privileged_state ? config_.state_dim : 0;
  if (config_.privileged_state) s.image_tokens = 0;
  s.dropout = config_.dropout;
  s.affordance = config_.method.has_branch();
  s.injection = config_.method.injection;
  Rng init(seed, 1);
  model_ = std::make_unique<ActModel>(s, init);
  WireCheckpoint(model_.get(), config_.pose_targets, s.state_dim);
}

namespace {

ActBatch MakeBatch(const learners::DemoRows& t, const std::vector<int64_t>& rows, int64_t chunk, bool full,
                   const learners::Normalizer& proprio, const learners::Normalizer& action,
                   const learners::Normalizer* state) {
  const int64_t n = static_cast<int64_t>(rows.size());
  ActBatch b;
  if (state) {
    b.state = Tensor::Empty({n, state->dim()});
    for (int64_t i = 0; i < n; ++i)
      state->Normalize(t.encoded.privileged_state[rows[i]].data(), b.state.data() + i * state->dim());
  }
  b.tokens = GatherRows(t.encoded.tokens, rows);
  if (full) {
    b.policy_features = GatherRows(t.encoded.policy_features, rows);
    b.wrist_features = GatherRows(t.encoded.wrist_features, rows);
  }
  b.proprio = Tensor::Empty({n, kProprioDim});
  b.actions = Tensor::Empty({n, chunk, kActionDim});
  b.action_pad = Tensor::Zeros({n, chunk});
  for (int64_t i = 0; i < n; ++i) {
    const int64_t r = rows[i];
    proprio.Normalize(t.encoded.proprio[r].data(), b.proprio.data() + i * kProprioDim);
    for (int64_t k = 0; k < chunk; ++k) {
      const bool past = r + k > t.demo_last[r];  // beyond the demo's end: its last action, padded
      action.Normalize(t.actions[t.Offset(r, k)].data(), b.actions.data() + (i * chunk + k) * kActionDim);
      b.action_pad.data()[i * chunk + k] = past ? 1.0f : 0.0f;
    }
  }
  return b;
}

}  // namespace

void ActLearner::Train(const learners::TrainSet& data, const learners::TrainOptions& o) {
  config_.Validate();
  if (config_.privileged_state) {
    if (data.demos.empty() || data.demos[0].state_dim == 0) G2P_FAIL("privileged_state: the demos hold no states");
    schema_.Set("state_dim", std::to_string(data.demos[0].state_dim));
  }
  Build(o.seed);
  const bool affordance = model_->injection() != nullptr, full = affordance || model_->shape().keypoints > 0;
  if (pose_reference_) pose_reference_->Fit(data.demos);
  const learners::DemoRows t =
      learners::MakeDemoRows(data, *encoder_, full, pose_reference_.get(), state_norm_ != nullptr);
  proprio_norm_->Fit(t.ProprioMatrix(), 1e-2);
  action_norm_->Fit(t.ActionMatrix(), 1e-2);
  if (state_norm_) state_norm_->Fit(t.StateMatrix(), 1e-3);
  config_.method.LoadPretrained(model_->injection());
  const learners::OptimiserConfig& opt_config = config_.optimiser;
  AdamW opt = opt_config.Optimiser(config_.method, *model_, model_->injection());
  const learners::TrainingRun run = opt_config.Run(name());
  CheckpointInfo info = learners::RunIdentity(name(), schema_, o.seed, data);
  config_.method.NameHeadsByContent(&info);
  trained_by_ = IdentityHash(info);
  model_->Train(true);
  learners::RunTraining(run, o, *state_, opt, model_->Parameters(), info, [&](int64_t step) {
    Rng draw = config_.streams.At(o.seed, learners::StepPurpose::kBatch, step);
    Rng dropout = config_.streams.At(o.seed, learners::StepPurpose::kDropout, step);
    std::vector<int64_t> batch_rows(opt_config.batch);
    for (auto& r : batch_rows) r = draw.Integer(0, t.size());
    const ActBatch b = MakeBatch(t, batch_rows, config_.chunk, full, *proprio_norm_, *action_norm_, state_norm_.get());
    Tensor noise = Tensor::Empty({opt_config.batch, config_.latent});
    config_.streams.At(o.seed, learners::StepPurpose::kNoise, step).FillNormal(noise, 0.0, 1.0);
    const ActLoss loss = ActLossOf((*model_)(b, noise, dropout), b, config_.kl_weight);
    return learners::LossValue{loss.total, {{"l1", loss.l1}, {"kl", loss.kl}}};
  });
  model_->Train(false);
}

std::vector<Action> ActLearner::PredictChunk(const learners::Frame& frame, Tensor* peaks, Tensor* subgoal) const {
  G2P_CHECK(model_ != nullptr, "ACT: Train or Load before acting");
  Tensor full, wrist, tokens;
  const bool affordance = model_->injection() != nullptr, keypoints = model_->shape().keypoints > 0;
  encoder_->Encode(frame, affordance || keypoints ? &full : nullptr, keypoints ? &wrist : nullptr, &tokens);
  ActBatch b;
  b.tokens = tokens.Reshape({1, tokens.size(0), tokens.size(1)});
  b.proprio = Tensor::Empty({1, kProprioDim});
  const auto proprio = learners::Proprio(frame);
  proprio_norm_->Normalize(proprio.data(), b.proprio.data());
  if (affordance || keypoints) b.policy_features = full.Reshape({1, full.size(0), full.size(1), full.size(2)});
  if (keypoints) b.wrist_features = wrist.Reshape({1, wrist.size(0), wrist.size(1), wrist.size(2)});
  if (state_norm_) {
    if (static_cast<int64_t>(frame.privileged_state.size()) != state_norm_->dim())
      G2P_FAIL("ACT privileged_state: the frame carries ", frame.privileged_state.size(), " state values, expected ",
               state_norm_->dim());
    b.state = Tensor::Empty({1, state_norm_->dim()});
    state_norm_->Normalize(frame.privileged_state.data(), b.state.data());
  }
  NoGradGuard no_grad;
  Rng unused(0);
  const ActOutput out = (*model_)(b, Tensor(), unused);
  if (peaks && out.peaks.defined()) *peaks = out.peaks.value();
  if (subgoal && out.subgoal.defined()) *subgoal = out.subgoal.value();
  std::vector<Action> chunk(config_.chunk);
  for (int64_t k = 0; k < config_.chunk; ++k) action_norm_->Unnormalize(out.actions.value().data() + k * kActionDim, chunk[k].data());
  return chunk;
}

namespace {

// One rollout: a queue of the current chunk's actions, or the temporal ensemble's history.
class ActPolicy final : public learners::Policy {
 public:
  explicit ActPolicy(const ActLearner& learner)
      : l_(learner), queue_(learner.settings().pose_targets ? std::optional(learner.pose_targets()) : std::nullopt) {}
  Action Act(const learners::Frame& frame) override {
    const ActConfig& c = l_.settings();
    if (!c.temporal_ensemble) {
      if (queue_.empty()) {
        const std::vector<Action> chunk = Predict(frame);
        queue_.Start(chunk.begin(), chunk.begin() + c.n_action_steps, queue_.readout());
      }
      return queue_.Next(frame);
    }
    // ACT's temporal ensembling: every chunk predicted in the last H steps votes for this step,
    // the oldest with weight exp(−m·0), newer ones exp(−m·i).
    history_.push_back(Predict(frame));
    if (static_cast<int64_t>(history_.size()) > c.chunk) history_.pop_front();
    Action sum{};
    double total = 0;
    const int64_t n = static_cast<int64_t>(history_.size());
    for (int64_t i = 0; i < n; ++i) {
      const double w = std::exp(-c.ensemble_m * static_cast<double>(i));
      const Action& a = history_[i][n - 1 - i];  // chunk i was predicted n−1−i steps ago
      for (int k = 0; k < kActionDim; ++k) sum[k] += w * a[k];
      total += w;
    }
    for (double& v : sum) v /= total;
    return queue_.Command(sum, frame);
  }
  learners::Readout LastReadout() const override { return queue_.readout(); }

 private:
  std::vector<Action> Predict(const learners::Frame& frame) {
    Tensor peaks, subgoal;  // filled only when the policy has the affordance branch
    const std::vector<Action> chunk = l_.PredictChunk(frame, &peaks, &subgoal);
    queue_.set_readout(learners::ReadoutOf(peaks, subgoal));
    return chunk;
  }
  const ActLearner& l_;
  learners::ActionQueue queue_;
  std::deque<std::vector<Action>> history_;
};

}  // namespace

std::unique_ptr<learners::Policy> ActLearner::NewPolicy(uint64_t) const {
  G2P_CHECK(model_ != nullptr, "ACT: Train or Load before making a policy");
  return std::make_unique<ActPolicy>(*this);
}

G2P_REGISTER_LEARNER("act", ActLearner, "ACT: a CVAE transformer predicting action chunks (Zhao et al. 2023)");

}  // namespace g2p::act
