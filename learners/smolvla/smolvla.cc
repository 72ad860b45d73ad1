// The SmolVLA-like learner: keys, vocabulary, flow-matching training and the chunking policy.
#include "learners/smolvla/smolvla.h"

#include <deque>
#include <optional>

#include "core/autodiff/ops.h"
#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/policy/action_queue.h"
#include "learners/policy/demo_rows.h"
#include "learners/policy/training_loop.h"

namespace g2p::smolvla {
namespace {
using learners::kProprioDim;
}  // namespace

void SmolVlaConfig::Register(ConfigSchema& s) {
  s.Add("chunk", &chunk, "actions per chunk (SmolVLA's chunk_size)");
  s.Add("n_action_steps", &n_action_steps, "actions of each chunk executed before integrating the next");
  s.Add("num_steps", &num_steps, "Euler steps of the flow from noise (t = 1) to actions (t = 0)");
  s.Add("noise_scale", &noise_scale,
        "standard deviation of the noise each chunk is integrated from: 1 samples the learned distribution, "
        "below 1 samples nearer its centre (0: one deterministic chunk per observation)");
  s.Add("width", &width, "prefix (VLM) width");
  s.Add("heads", &heads, "attention heads (the expert's queries, keys and values have the same)");
  s.Add("layers", &layers, "layers of the prefix stack and of the action expert");
  s.Add("self_attn_every_n", &self_attn_every_n,
        "every n-th expert layer attends jointly to the prefix and the actions; the others cross-attend to the prefix");
  s.Add("expert_width", &expert_width, "the action expert's hidden size as a fraction of the prefix width");
  s.Add("keypoints", &keypoints, "learned spatial-softmax keypoint tokens per camera among the image tokens");
  s.Add("max_state_dim", &max_state_dim, "the state token's input, proprio zero-padded to this size");
  s.Add("max_action_dim", &max_action_dim, "actions zero-padded to this size (the loss reads the real ones)");
  s.Add("min_period", &min_period, "the time embedding's shortest period");
  s.Add("max_period", &max_period, "the time embedding's longest period");
  s.Add("pose_targets", &pose_targets,
        "predict where each action sends the hand (position, orientation) and command the Δ to it when executed");
  s.Add("vocabulary", &vocabulary, "the instructions' words (set from the demos when training)");
  optimiser.Register(s);
  method.Register(s);
  streams.Register(s);
  observation.Register(s);
  s.MarkInference({"n_action_steps", "num_steps", "noise_scale"});
  s.MarkOmittedAtDefault({"noise_scale"});  // added after stores held VLA runs: their evaluations keep their hashes
}

void SmolVlaConfig::Validate() const {
  for (const auto& [key, v] : std::vector<std::pair<const char*, int64_t>>{{"chunk", chunk},
                                                                           {"num_steps", num_steps},
                                                                           {"width", width},
                                                                           {"heads", heads},
                                                                           {"layers", layers},
                                                                           {"self_attn_every_n", self_attn_every_n}})
    if (v <= 0) G2P_FAIL("smolvla key '", key, "' must be positive, got ", v);
  if (n_action_steps < 1 || n_action_steps > chunk)
    G2P_FAIL("smolvla key 'n_action_steps' must be in [1, chunk = ", chunk, "], got ", n_action_steps);
  if (width % heads != 0 || (width / heads) % 2 != 0)
    G2P_FAIL("smolvla key 'width' (", width, ") must be a multiple of 2 · heads (", 2 * heads, ") for rotary positions");
  const auto expert = static_cast<int64_t>(static_cast<double>(width) * expert_width);
  if (expert < 2 || expert % 2 != 0)
    G2P_FAIL("smolvla key 'expert_width': width · expert_width must be an even size of at least 2, got ", expert);
  if (keypoints < 0) G2P_FAIL("smolvla key 'keypoints' must be 0 or positive, got ", keypoints);
  if (!(noise_scale >= 0)) G2P_FAIL("smolvla key 'noise_scale' must be 0 or positive, got ", noise_scale);
  if (max_state_dim < kProprioDim)
    G2P_FAIL("smolvla key 'max_state_dim' must hold the proprio (", kProprioDim, "), got ", max_state_dim);
  if (max_action_dim < kActionDim)
    G2P_FAIL("smolvla key 'max_action_dim' must hold the action (", kActionDim, "), got ", max_action_dim);
  if (!(min_period > 0 && max_period > min_period))
    G2P_FAIL("smolvla keys 'min_period' and 'max_period' must satisfy 0 < min < max, got ", min_period, ", ",
             max_period);
  method.Validate("smolvla");
  streams.Validate("smolvla");
}

SmolVlaLearner::SmolVlaLearner() : PolicyLearner("smolvla", "SmolVLA") {
  config_.Register(schema_);
}

void SmolVlaLearner::Build(uint64_t seed) {
  config_.Validate();
  vocabulary_ = Vocabulary::FromText(config_.vocabulary);
  encoder_ = std::make_unique<learners::ObservationEncoder>(config_.observation);
  VlaShape s;
  s.channels = encoder_->channels();
  s.image_tokens = encoder_->tokens();
  s.keypoints = config_.keypoints;
  s.vocabulary = vocabulary_.size();
  s.width = config_.width;
  s.heads = config_.heads;
  s.layers = config_.layers;
  s.self_attn_every_n = config_.self_attn_every_n;
  s.expert_width = config_.expert_width;
  s.chunk = config_.chunk;
  s.state_dim = config_.max_state_dim;
  s.action_dim = config_.max_action_dim;
  s.min_period = config_.min_period;
  s.max_period = config_.max_period;
  s.affordance = config_.method.has_branch();
  s.injection = config_.method.injection;
  Rng init(seed, 1);
  model_ = std::make_unique<VlaModel>(s, init);
  WireCheckpoint(model_.get(), config_.pose_targets, 0);
}

namespace {

bool NeedsFeatures(const VlaModel& m) {
  return m.shape().keypoints > 0 || m.shape().affordance;
}

// The rows' prefix inputs: image tokens (and feature maps when keypoints or the affordance branch
// read them), the instruction's ids, the normalised proprio zero-padded to the state width.
VlaBatch MakeBatch(const learners::DemoRows& t, const learners::TrainSet& data, const std::vector<int64_t>& rows,
                   const Vocabulary& vocabulary, const VlaModel& model, const learners::Normalizer& proprio) {
  const int64_t n = static_cast<int64_t>(rows.size()), sd = model.shape().state_dim;
  VlaBatch b;
  b.tokens = GatherRows(t.encoded.tokens, rows);
  if (NeedsFeatures(model)) {
    b.policy_features = GatherRows(t.encoded.policy_features, rows);
    b.wrist_features = GatherRows(t.encoded.wrist_features, rows);
  }
  b.state = Tensor::Zeros({n, sd});
  for (int64_t i = 0; i < n; ++i) {
    proprio.Normalize(t.encoded.proprio[rows[i]].data(), b.state.data() + i * sd);
    b.words.push_back(vocabulary.Encode(data.InstructionOf(t.encoded.index[rows[i]].first)));
  }
  return b;
}

// The chunk of each row (normalised, zero-padded to the action width) and where it runs past
// its demo's end (SmolVLA's actions_is_pad: masked out of the loss).
void ActionChunks(const learners::DemoRows& t, const std::vector<int64_t>& rows, int64_t chunk, int64_t width,
                  const learners::Normalizer& action, Tensor* actions, Tensor* pad) {
  const int64_t n = static_cast<int64_t>(rows.size());
  *actions = Tensor::Zeros({n, chunk, width});
  *pad = Tensor::Zeros({n, chunk});
  for (int64_t i = 0; i < n; ++i)
    for (int64_t k = 0; k < chunk; ++k) {
      const int64_t r = rows[i];
      action.Normalize(t.actions[t.Offset(r, k)].data(), actions->data() + (i * chunk + k) * width);
      pad->data()[i * chunk + k] = r + k > t.demo_last[r] ? 1.0f : 0.0f;
    }
}

}  // namespace

void SmolVlaLearner::Train(const learners::TrainSet& data, const learners::TrainOptions& o) {
  config_.Validate();
  std::vector<std::string> texts;  // the instructions the demos were recorded under
  for (size_t d = 0; d < data.demos.size(); ++d) texts.push_back(data.InstructionOf(d));
  schema_.Set("vocabulary", Vocabulary::Build(texts).Text());
  Build(o.seed);
  if (pose_reference_) pose_reference_->Fit(data.demos);
  const learners::DemoRows t = learners::MakeDemoRows(data, *encoder_, NeedsFeatures(*model_), pose_reference_.get(), false);
  proprio_norm_->Fit(t.ProprioMatrix(), 1e-2);
  action_norm_->Fit(t.ActionMatrix(), 1e-2);  // SmolVLA's MEAN_STD for state and action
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
    std::vector<int64_t> rows(opt_config.batch);
    for (auto& r : rows) r = draw.Integer(0, t.size());
    std::vector<double> time(opt_config.batch);
    for (double& s : time) s = FlowTime(draw.Uniform());
    const VlaBatch b = MakeBatch(t, data, rows, vocabulary_, *model_, *proprio_norm_);
    Tensor actions, pad;
    ActionChunks(t, rows, config_.chunk, config_.max_action_dim, *action_norm_, &actions, &pad);
    Tensor noise = Tensor::Empty(actions.shape());
    config_.streams.At(o.seed, learners::StepPurpose::kNoise, step).FillNormal(noise, 0.0, 1.0);
    // x_t = t·ε + (1 − t)·a, target u = ε − a.
    Tensor x_t = Tensor::Empty(actions.shape()), target = Tensor::Empty(actions.shape());
    const int64_t per = config_.chunk * config_.max_action_dim;
    for (int64_t i = 0; i < actions.numel(); ++i) {
      const float s = static_cast<float>(time[i / per]);
      x_t.data()[i] = s * noise.data()[i] + (1.0f - s) * actions.data()[i];
      target.data()[i] = noise.data()[i] - actions.data()[i];
    }
    const Var v = model_->Velocity(model_->Prefix(b), Constant(x_t), time);
    const Var mse = FlowMatchingLoss(v, target, pad, kActionDim);
    return learners::LossValue{mse, {{"mse", mse}}};
  });
  model_->Train(false);
}

VlaBatch SmolVlaLearner::Observe(const learners::Frame& frame) const {
  G2P_CHECK(model_ != nullptr, "SmolVLA: Train or Load before acting");
  VlaBatch b;
  Tensor policy, wrist, tokens;
  const bool full = NeedsFeatures(*model_);
  encoder_->Encode(frame, full ? &policy : nullptr, full ? &wrist : nullptr, &tokens);
  b.tokens = tokens.Reshape({1, tokens.size(0), tokens.size(1)});
  if (full) {
    b.policy_features = policy.Reshape({1, policy.size(0), policy.size(1), policy.size(2)});
    b.wrist_features = wrist.Reshape({1, wrist.size(0), wrist.size(1), wrist.size(2)});
  }
  b.state = Tensor::Zeros({1, config_.max_state_dim});
  const auto proprio = learners::Proprio(frame);
  proprio_norm_->Normalize(proprio.data(), b.state.data());
  b.words = {vocabulary_.Encode(frame.instruction)};
  return b;
}

std::vector<Action> SmolVlaLearner::PredictChunk(const learners::Frame& frame, Rng& rng, Tensor* peaks,
                                                 Tensor* subgoal) const {
  const VlaBatch b = Observe(frame);
  Tensor noise = Tensor::Empty({1, config_.chunk, config_.max_action_dim});
  rng.FillNormal(noise, 0.0, config_.noise_scale);
  VlaPrefix prefix;
  const Tensor x = model_->Sample(b, noise, config_.num_steps, true, &prefix);
  if (peaks && prefix.peaks.defined()) *peaks = prefix.peaks.value();
  if (subgoal && prefix.subgoal.defined()) *subgoal = prefix.subgoal.value();
  std::vector<Action> chunk(config_.chunk);
  for (int64_t k = 0; k < config_.chunk; ++k)
    action_norm_->Unnormalize(x.data() + k * config_.max_action_dim, chunk[k].data());
  return chunk;
}

namespace {

// One rollout: the queue of the current chunk's actions, and its own noise stream.
class SmolVlaPolicy final : public learners::Policy {
 public:
  SmolVlaPolicy(const SmolVlaLearner& learner, uint64_t seed)
      : l_(learner),
        queue_(learner.settings().pose_targets ? std::optional(learner.pose_targets()) : std::nullopt),
        rng_(seed, 7) {}
  Action Act(const learners::Frame& frame) override {
    if (queue_.empty()) {
      Tensor peaks, subgoal;
      const std::vector<Action> chunk = l_.PredictChunk(frame, rng_, &peaks, &subgoal);
      queue_.Start(chunk.begin(), chunk.begin() + l_.settings().n_action_steps, learners::ReadoutOf(peaks, subgoal));
    }
    return queue_.Next(frame);
  }
  learners::Readout LastReadout() const override { return queue_.readout(); }

 private:
  const SmolVlaLearner& l_;
  learners::ActionQueue queue_;
  Rng rng_;
};

}  // namespace

std::unique_ptr<learners::Policy> SmolVlaLearner::NewPolicy(uint64_t seed) const {
  G2P_CHECK(model_ != nullptr, "SmolVLA: Train or Load before making a policy");
  return std::make_unique<SmolVlaPolicy>(*this, seed);
}

G2P_REGISTER_LEARNER("smolvla", SmolVlaLearner,
                     "a SmolVLA-like VLA: prefix of image, word, state and affordance tokens, a flow-matching action "
                     "expert (Shukor et al. 2025), at a CPU scale and trained from scratch");

}  // namespace g2p::smolvla
