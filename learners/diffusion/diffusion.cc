// The Diffusion Policy learner: configuration, training, checkpoints and the rollout policy.
#include "learners/diffusion/diffusion.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>

#include "core/autodiff/ops.h"
#include "core/io/safetensors.h"
#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "core/parallel/parallel.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/policy/action_queue.h"
#include "learners/policy/demo_rows.h"
#include "learners/policy/feature_shift.h"
#include "learners/policy/training_loop.h"

namespace g2p::diffusion {
namespace {
using learners::kProprioDim;
}  // namespace

void DiffusionConfig::Register(ConfigSchema& s) {
  s.Add("horizon", &horizon, "actions in each sampled sequence (a multiple of 2^(levels-1))");
  s.Add("n_obs_steps", &n_obs_steps, "frames of observation history the policy is conditioned on");
  s.Add("n_action_steps", &n_action_steps, "actions executed from the current step before sampling again");
  s.Add("down_dims", &down_dims, "UNet widths per level (the original's 256,512,1024)");
  s.Add("step_embed_dim", &step_embed_dim, "diffusion-step embedding width");
  s.Add("kernel", &kernel, "temporal convolution width");
  s.Add("groups", &groups, "GroupNorm groups");
  s.Add("keypoints", &keypoints, "learned spatial-softmax keypoints per camera");
  s.Add("obs_feature_dim", &obs_feature_dim, "features per camera and frame");
  s.Add("grid_pool", &grid_pool, "backbone cells per side of the pooled grid in each camera's feature (0: none)");
  s.Add("feature_shift", &feature_shift,
        "training: shift each frame's feature maps by up to this many backbone cells (the original's random crop; 0: "
        "none)");
  s.Add("train_timesteps", &train_timesteps, "diffusion steps of the noise schedule (squaredcos_cap_v2)");
  s.Add("inference_steps", &inference_steps, "DDIM steps when sampling");
  s.Add("sampler", &sampler, "ddim (inference_steps) or ddpm (every train_timesteps step)");
  s.Add("pose_targets", &pose_targets,
        "predict where each action sends the hand (position, orientation) and command the Δ to it when executed");
  optimiser.Register(s);
  s.Add("ema", &ema, "act with an exponential moving average of the weights");
  s.Add("ema_power", &ema_power, "the EMA's decay power: decay = 1 - (1 + step)^-power");
  s.Add("privileged_state", &privileged_state,
        "diagnostic: observe the simulator's state (object poses) instead of images (target_only only)");
  s.Add("aux_state_weight", &aux_state_weight,
        "training: weight of an auxiliary loss predicting the simulator's state of the current frame from the "
        "cameras' features (a label only; the policy acts on observations; 0: off)");
  s.Add("min_snr_gamma", &min_snr_gamma,
        "training: weight each sample's noise error by min(SNR, gamma)/SNR of its timestep (Min-SNR-gamma, beyond "
        "the original; 0: uniform, the original's)");
  s.Add("state_dim", &state_dim, "size of the simulator's state (set from the demos when training)");
  method.Register(s);
  streams.Register(s);
  observation.Register(s);
  s.MarkInference({"n_action_steps", "inference_steps", "sampler"});
  // Added after stores held Diffusion Policy runs: their identities stay as they were.
  s.MarkOmittedAtDefault({"feature_shift", "aux_state_weight", "min_snr_gamma"});
}

void DiffusionConfig::Validate() const {
  const auto positive = [](const char* key, int64_t v) {
    if (v <= 0) G2P_FAIL("diffusion key '", key, "' must be positive, got ", v);
  };
  for (const auto& [key, v] : std::vector<std::pair<const char*, int64_t>>{{"horizon", horizon},
                                                                           {"n_obs_steps", n_obs_steps},
                                                                           {"step_embed_dim", step_embed_dim},
                                                                           {"kernel", kernel},
                                                                           {"groups", groups},
                                                                           {"keypoints", keypoints},
                                                                           {"obs_feature_dim", obs_feature_dim},
                                                                           {"train_timesteps", train_timesteps}})
    positive(key, v);
  for (int64_t d : down_dims)
    if (d <= 0 || d % groups != 0)
      G2P_FAIL("diffusion key 'down_dims': every width must be a positive multiple of 'groups' (", groups, "), got ",
               d);
  if (grid_pool < 0 || (grid_pool > 0 && kFeatureGrid % grid_pool != 0))
    G2P_FAIL("diffusion key 'grid_pool' must be 0 or divide ", kFeatureGrid, ", got ", grid_pool);
  if (feature_shift < 0 || feature_shift >= kFeatureGrid)
    G2P_FAIL("diffusion key 'feature_shift' must be in [0, ", kFeatureGrid, "), got ", feature_shift);
  if (kernel % 2 == 0) G2P_FAIL("diffusion key 'kernel' must be odd (same-length convolutions), got ", kernel);
  if (step_embed_dim % 2 != 0 || step_embed_dim < 4)
    G2P_FAIL("diffusion key 'step_embed_dim' must be even and at least 4, got ", step_embed_dim);
  const int64_t multiple = int64_t{1} << (down_dims.size() - 1);
  if (horizon % multiple != 0)
    G2P_FAIL("diffusion key 'horizon' (", horizon, ") must be a multiple of ", multiple, " for ", down_dims.size(),
             " UNet levels");
  if (n_action_steps < 1 || n_obs_steps - 1 + n_action_steps > horizon)
    G2P_FAIL("diffusion key 'n_action_steps' must be in [1, horizon - n_obs_steps + 1 = ", horizon - n_obs_steps + 1,
             "], got ", n_action_steps);
  if (inference_steps < 1 || inference_steps > train_timesteps)
    G2P_FAIL("diffusion key 'inference_steps' must be in [1, train_timesteps = ", train_timesteps, "], got ",
             inference_steps);
  if (sampler != "ddim" && sampler != "ddpm") FailUnknownName("diffusion sampler", sampler, {"ddim", "ddpm"});
  method.Validate("diffusion");
  streams.Validate("diffusion");
  if (!(min_snr_gamma >= 0.0) || !std::isfinite(min_snr_gamma))
    G2P_FAIL("diffusion key 'min_snr_gamma' must be a finite number ≥ 0 (0: off), got ", min_snr_gamma);
  if (!(aux_state_weight >= 0.0))
    G2P_FAIL("diffusion key 'aux_state_weight' must be at least 0, got ", aux_state_weight);
  if (privileged_state && aux_state_weight > 0.0)
    G2P_FAIL("diffusion key 'aux_state_weight' asks the cameras for the state; 'privileged_state' has no cameras");
  if (privileged_state && method.has_branch())
    G2P_FAIL("diffusion key 'privileged_state' is a diagnostic of target_only, not of method '", method.name, "'");
}

DiffusionLearner::DiffusionLearner() : PolicyLearner("diffusion", "Diffusion Policy") {
  config_.Register(schema_);
}

DiffusionShape DiffusionLearner::Shape() const {
  DiffusionShape s;
  s.channels = encoder_->channels();
  s.n_obs_steps = config_.n_obs_steps;
  s.keypoints = config_.keypoints;
  s.obs_feature_dim = config_.obs_feature_dim;
  s.grid_pool = config_.grid_pool;
  s.state_dim = config_.privileged_state ? config_.state_dim : 0;
  s.aux_state_dim = config_.aux_state_weight > 0.0 ? config_.state_dim : 0;
  s.unet.input_dim = kActionDim;
  s.unet.step_embed_dim = config_.step_embed_dim;
  s.unet.down_dims = config_.down_dims;
  s.unet.kernel = static_cast<int>(config_.kernel);
  s.unet.groups = static_cast<int>(config_.groups);
  s.affordance = config_.method.has_branch();
  s.injection = config_.method.injection;
  return s;
}

void DiffusionLearner::Build(uint64_t seed) {
  config_.Validate();
  encoder_ = std::make_unique<learners::ObservationEncoder>(config_.observation);
  schedule_ = std::make_unique<NoiseSchedule>(config_.train_timesteps);
  Rng init(seed, 1);
  model_ = std::make_unique<DiffusionModel>(Shape(), init);
  model_->Train(false);
  WireCheckpoint(model_.get(), config_.pose_targets, config_.uses_state() ? config_.state_dim : 0);
}

namespace {

// The frames of a sample whose current step is row r: rows r − (n_obs − 1) … r, clamped to the
// demo (the original repeats the first frame before a demo's start).
std::vector<int64_t> ObsRows(const learners::DemoRows& t, const std::vector<int64_t>& rows, int64_t n_obs) {
  std::vector<int64_t> out;
  for (int64_t r : rows)
    for (int64_t i = 0; i < n_obs; ++i) out.push_back(t.Offset(r, i - (n_obs - 1)));
  return out;
}

// The frames' states when sim_state is given (the privileged diagnostic's input, the auxiliary
// loss's target), their features unless `privileged`.
// Every frame's maps of either camera shifted by up to `shift` cells, each by its own draw of rng,
// as the original crops every image of a batch on its own; the affordance heads see the
// current frame's shifted maps.
DiffusionBatch MakeBatch(const learners::DemoRows& t, const std::vector<int64_t>& rows, int64_t n_obs, bool affordance,
                         const learners::Normalizer& proprio, const learners::Normalizer* sim_state, bool privileged,
                         int64_t shift, Rng& rng) {
  const int64_t n = static_cast<int64_t>(rows.size());
  const std::vector<int64_t> obs = ObsRows(t, rows, n_obs);
  DiffusionBatch b;
  if (sim_state) {
    b.state = Tensor::Empty({n, n_obs * sim_state->dim()});
    for (size_t i = 0; i < obs.size(); ++i)
      sim_state->Normalize(t.encoded.privileged_state[obs[i]].data(), b.state.data() + i * sim_state->dim());
  }
  if (!privileged) {
    b.policy_features = GatherRows(t.encoded.policy_features, obs);
    b.wrist_features = GatherRows(t.encoded.wrist_features, obs);
    learners::RandomShift(b.policy_features, shift, rng);
    learners::RandomShift(b.wrist_features, shift, rng);
  }
  // Row r's own frame is the last of its history: obs[i · n_obs + n_obs − 1] = rows[i].
  if (affordance) b.current_features = b.policy_features.Slice(0, n_obs - 1, n * n_obs, n_obs).Contiguous();
  b.proprio = Tensor::Empty({n, n_obs * kProprioDim});
  for (size_t i = 0; i < obs.size(); ++i)
    proprio.Normalize(t.encoded.proprio[obs[i]].data(), b.proprio.data() + i * kProprioDim);
  return b;
}

// The action window of each sample: rows r − (n_obs − 1) … r − (n_obs − 1) + H − 1, clamped to
// the demo (its last action repeats past the end), min–max normalised. Every row is a sample's
// current step; the original's pad_after = n_action_steps − 1 leaves a demo's last steps out,
// but ours end past success, where holding still is part of the lesson.
Tensor ActionWindows(const learners::DemoRows& t, const std::vector<int64_t>& rows, int64_t n_obs, int64_t horizon,
                     const learners::Normalizer& action) {
  const int64_t n = static_cast<int64_t>(rows.size());
  Tensor a = Tensor::Empty({n, horizon, kActionDim});
  for (int64_t i = 0; i < n; ++i)
    for (int64_t k = 0; k < horizon; ++k)
      action.Normalize(t.actions[t.Offset(rows[i], k - (n_obs - 1))].data(), a.data() + (i * horizon + k) * kActionDim);
  return a;
}

// The auxiliary loss: the mean squared error of the head's state from the current frame's camera
// features against the current frame's normalised state (the last of each history in `state`).
Var AuxStateLoss(const DiffusionModel& model, const Var& cameras, const Tensor& state, int64_t n_obs) {
  const int64_t n = state.size(0), dim = state.size(1) / n_obs;
  const Tensor current = state.Reshape({n, n_obs, dim}).Slice(1, n_obs - 1, n_obs).Contiguous().Reshape({n, dim});
  return Mean(Pow(model.PredictState(cameras) - Constant(current), 2.0));
}

}  // namespace

Tensor MinSnrWeights(const NoiseSchedule& schedule, const std::vector<int64_t>& t, double gamma) {
  Tensor w = Tensor::Empty({static_cast<int64_t>(t.size()), 1, 1});
  for (size_t b = 0; b < t.size(); ++b) {
    const double a = schedule.alpha_cumprod(t[b]), snr = a / (1.0 - a);
    w.data()[b] = static_cast<float>(std::min(snr, gamma) / snr);
  }
  return w;
}

Var NoiseLoss(const Var& predicted, const Tensor& noise, const Tensor& weights) {
  const Var squared = Pow(predicted - Constant(noise), 2.0);
  return Mean(weights.defined() ? Mul(squared, Constant(weights)) : squared);
}

void DiffusionLearner::Train(const learners::TrainSet& data, const learners::TrainOptions& o) {
  config_.Validate();
  if (config_.uses_state()) {
    if (data.demos.empty() || data.demos[0].state_dim == 0)
      G2P_FAIL(config_.privileged_state ? "privileged_state" : "aux_state_weight", ": the demos hold no states");
    schema_.Set("state_dim", std::to_string(data.demos[0].state_dim));
  }
  Build(o.seed);
  const DiffusionShape shape = Shape();
  // The model that trains; model_ acts, as the EMA of its weights (or their copy).
  Rng init(o.seed, 1);
  DiffusionModel trained(shape, init);
  if (pose_reference_) pose_reference_->Fit(data.demos);
  const learners::DemoRows t =
      learners::MakeDemoRows(data, *encoder_, !config_.privileged_state, pose_reference_.get(), state_norm_ != nullptr);
  proprio_norm_->Fit(t.ProprioMatrix(), 1e-2);
  action_norm_->FitRange(t.ActionMatrix(), 1e-2);
  if (state_norm_) state_norm_->Fit(t.StateMatrix(), 1e-3);
  config_.method.LoadPretrained(trained.injection());
  const learners::OptimiserConfig& opt_config = config_.optimiser;
  AdamW opt = opt_config.Optimiser(config_.method, trained, trained.injection());
  const std::vector<Var> params = trained.Parameters();
  std::vector<Tensor> acting;
  for (const Var& p : model_->Parameters()) acting.push_back(p.value());
  Ema ema(params, acting, {.power = config_.ema_power});
  Container resumable;  // the policy checkpoint's tensors and the trained weights
  resumable.Adopt("", state_.get());
  resumable.Adopt("trained", &trained);
  const learners::TrainingRun run = opt_config.Run(name());
  CheckpointInfo info = learners::RunIdentity(name(), schema_, o.seed, data);
  config_.method.NameHeadsByContent(&info);
  trained_by_ = IdentityHash(info);
  trained.Train(true);
  const int64_t h = config_.horizon, n_obs = config_.n_obs_steps;
  learners::RunTraining(
      run, o, resumable, opt, params, info,
      [&](int64_t step) {
        Rng draw = config_.streams.At(o.seed, learners::StepPurpose::kBatch, step);
        std::vector<int64_t> rows(opt_config.batch), timesteps(opt_config.batch);
        for (auto& r : rows) r = draw.Integer(0, t.size());
        for (auto& k : timesteps) k = draw.Integer(0, config_.train_timesteps);
        const DiffusionBatch b = MakeBatch(t, rows, n_obs, shape.affordance, *proprio_norm_, state_norm_.get(),
                                           config_.privileged_state, config_.feature_shift, draw);
        const Tensor actions = ActionWindows(t, rows, n_obs, h, *action_norm_);
        Tensor noise = Tensor::Empty(actions.shape());
        config_.streams.At(o.seed, learners::StepPurpose::kNoise, step).FillNormal(noise, 0.0, 1.0);
        const Var noisy = Constant(schedule_->AddNoise(actions, noise, timesteps));
        Var cameras;
        const Var c = trained.Conditioning(b, nullptr, nullptr, shape.aux_state_dim > 0 ? &cameras : nullptr);
        const Var predicted = trained.PredictNoise(noisy, timesteps, c);
        const Var mse = NoiseLoss(
            predicted, noise,
            config_.min_snr_gamma > 0 ? MinSnrWeights(*schedule_, timesteps, config_.min_snr_gamma) : Tensor());
        if (shape.aux_state_dim == 0) return learners::LossValue{mse, {{"mse", mse}}};
        const Var aux = AuxStateLoss(trained, cameras, b.state, n_obs);
        return learners::LossValue{mse + aux * config_.aux_state_weight, {{"mse", mse}, {"aux_state", aux}}};
      },
      // Without the EMA, the update at step 0 (decay 0) copies the trained weights every step.
      [&](int64_t step) { ema.UpdateAt(params, config_.ema ? step : 0); });
}

std::vector<Action> DiffusionLearner::PredictSequence(const std::vector<learners::Frame>& frames, Rng& rng,
                                                      Tensor* peaks, Tensor* subgoal) const {
  Tensor p, g;
  std::vector<std::vector<Action>> one = Predict({frames}, {&rng}, peaks ? &p : nullptr, subgoal ? &g : nullptr);
  if (peaks) *peaks = p;
  if (subgoal) *subgoal = g;
  return std::move(one[0]);
}

std::vector<std::vector<Action>> DiffusionLearner::PredictSequences(
    const std::vector<std::vector<learners::Frame>>& histories, const std::vector<Rng*>& rngs,
    std::vector<learners::Readout>* readouts) const {
  Tensor p, g;
  std::vector<std::vector<Action>> out = Predict(histories, rngs, readouts ? &p : nullptr, readouts ? &g : nullptr);
  if (readouts) {
    readouts->clear();
    const auto row = [](const Tensor& t, int64_t b) {
      return t.defined() ? t.Slice(0, b, b + 1).Contiguous() : t;
    };
    for (size_t b = 0; b < out.size(); ++b)
      readouts->push_back(learners::ReadoutOf(row(p, static_cast<int64_t>(b)), row(g, static_cast<int64_t>(b))));
  }
  return out;
}

DiffusionBatch DiffusionLearner::StateBatch(const std::vector<std::vector<learners::Frame>>& histories) const {
  const int64_t n_obs = config_.n_obs_steps, dim = state_norm_->dim();
  DiffusionBatch b;
  b.state = Tensor::Empty({static_cast<int64_t>(histories.size()), n_obs * dim});
  for (size_t s = 0; s < histories.size(); ++s)
    for (int64_t i = 0; i < n_obs; ++i) {
      const learners::Frame& frame = histories[s][i];
      if (static_cast<int64_t>(frame.privileged_state.size()) != dim)
        G2P_FAIL("Diffusion Policy privileged_state: the frame carries ", frame.privileged_state.size(),
                 " state values, expected ", dim);
      state_norm_->Normalize(frame.privileged_state.data(), b.state.data() + (s * n_obs + i) * dim);
    }
  return b;
}

std::vector<std::vector<Action>> DiffusionLearner::Predict(const std::vector<std::vector<learners::Frame>>& histories,
                                                           const std::vector<Rng*>& rngs, Tensor* peaks,
                                                           Tensor* subgoal) const {
  G2P_CHECK(model_ != nullptr, "Diffusion Policy: Train or Load before acting");
  const int64_t n_obs = config_.n_obs_steps, h = config_.horizon, n = static_cast<int64_t>(histories.size());
  G2P_CHECK(n > 0 && rngs.size() == histories.size(), n, rngs.size());
  const int64_t c = encoder_->channels(), cells = c * kFeatureGrid * kFeatureGrid;
  DiffusionBatch b = config_.privileged_state ? StateBatch(histories) : DiffusionBatch{};
  if (!config_.privileged_state) {
    b.policy_features = Tensor::Empty({n * n_obs, c, kFeatureGrid, kFeatureGrid});
    b.wrist_features = Tensor::Empty({n * n_obs, c, kFeatureGrid, kFeatureGrid});
  }
  b.proprio = Tensor::Empty({n, n_obs * kProprioDim});
  for (const auto& frames : histories) G2P_CHECK(static_cast<int64_t>(frames.size()) == n_obs, frames.size(), n_obs);
  ParallelFor(n * n_obs, 1, [&](int64_t lo, int64_t hi) {  // the frozen backbone, frame by frame
    for (int64_t r = lo; r < hi; ++r) {
      const learners::Frame& frame = histories[r / n_obs][r % n_obs];
      if (!config_.privileged_state) {
        Tensor policy, wrist;
        encoder_->Encode(frame, &policy, &wrist, nullptr);
        std::copy_n(policy.data(), cells, b.policy_features.data() + r * cells);
        std::copy_n(wrist.data(), cells, b.wrist_features.data() + r * cells);
      }
      const auto proprio = learners::Proprio(frame);
      proprio_norm_->Normalize(proprio.data(), b.proprio.data() + r * kProprioDim);
    }
  });
  if (model_->injection())  // each sequence's newest frame
    b.current_features = Slice(Var(b.policy_features), 0, n_obs - 1, n * n_obs, n_obs).value().Contiguous();
  NoGradGuard no_grad;
  Var p, g;
  const Var cond = model_->Conditioning(b, peaks ? &p : nullptr, subgoal ? &g : nullptr);  // once per sequence
  if (peaks && p.defined()) *peaks = p.value();
  if (subgoal && g.defined()) *subgoal = g.value();
  const Tensor x = SampleSequences(*model_, *schedule_, cond, {config_.sampler, config_.inference_steps, h}, rngs);
  std::vector<std::vector<Action>> sequences(n, std::vector<Action>(h));
  for (int64_t s = 0; s < n; ++s)
    for (int64_t k = 0; k < h; ++k)
      action_norm_->Unnormalize(x.data() + (s * h + k) * kActionDim, sequences[s][k].data());
  return sequences;
}

namespace {

// One rollout: the last n_obs_steps frames and the queue of the current sequence's actions.
// Act is Observe, then Start with a sequence when NeedsSequence, then Next; ActTogether runs the
// same three over several policies with their sequences sampled in one batch.
class DiffusionPolicy final : public learners::Policy {
 public:
  DiffusionPolicy(const DiffusionLearner& learner, uint64_t seed)
      : l_(learner),
        queue_(learner.settings().pose_targets ? std::optional(learner.pose_targets()) : std::nullopt),
        rng_(seed, 7) {}
  Action Act(const learners::Frame& frame) override {
    Observe(frame);
    if (NeedsSequence()) {
      Tensor peaks, subgoal;
      const std::vector<Action> seq = l_.PredictSequence(history(), rng_, &peaks, &subgoal);
      Start(seq, learners::ReadoutOf(peaks, subgoal));
    }
    return Next(frame);
  }
  learners::Readout LastReadout() const override { return queue_.readout(); }

  void Observe(const learners::Frame& frame) {
    if (history_.empty()) history_.assign(l_.settings().n_obs_steps, frame);  // the first frame, repeated
    history_.pop_front();
    history_.push_back(frame);
  }
  bool NeedsSequence() const { return queue_.empty(); }
  std::vector<learners::Frame> history() const { return {history_.begin(), history_.end()}; }
  Rng& rng() { return rng_; }
  void Start(const std::vector<Action>& seq, learners::Readout readout) {
    const DiffusionConfig& c = l_.settings();
    // Executed from the current step, index n_obs − 1 of the sequence.
    queue_.Start(seq.begin() + (c.n_obs_steps - 1), seq.begin() + (c.n_obs_steps - 1) + c.n_action_steps,
                 std::move(readout));
  }
  Action Next(const learners::Frame& frame) { return queue_.Next(frame); }

 private:
  const DiffusionLearner& l_;
  learners::ActionQueue queue_;
  Rng rng_;
  std::deque<learners::Frame> history_;
};

}  // namespace

std::vector<Action> DiffusionLearner::ActTogether(const std::vector<learners::Policy*>& policies,
                                                  const std::vector<learners::Frame>& frames) const {
  G2P_CHECK(policies.size() == frames.size(), policies.size(), frames.size());
  std::vector<DiffusionPolicy*> mine, starting;
  for (learners::Policy* p : policies) {
    auto* d = dynamic_cast<DiffusionPolicy*>(p);
    G2P_CHECK(d != nullptr, "ActTogether: a policy not made by a Diffusion Policy learner");
    mine.push_back(d);
  }
  std::vector<std::vector<learners::Frame>> histories;
  std::vector<Rng*> rngs;
  for (size_t i = 0; i < mine.size(); ++i) {
    mine[i]->Observe(frames[i]);
    if (!mine[i]->NeedsSequence()) continue;
    starting.push_back(mine[i]);
    histories.push_back(mine[i]->history());
    rngs.push_back(&mine[i]->rng());
  }
  if (!starting.empty()) {
    std::vector<learners::Readout> readouts;
    const std::vector<std::vector<Action>> seqs = PredictSequences(histories, rngs, &readouts);
    for (size_t i = 0; i < starting.size(); ++i) starting[i]->Start(seqs[i], std::move(readouts[i]));
  }
  std::vector<Action> actions;
  for (size_t i = 0; i < mine.size(); ++i) actions.push_back(mine[i]->Next(frames[i]));
  return actions;
}

std::unique_ptr<learners::Policy> DiffusionLearner::NewPolicy(uint64_t seed) const {
  G2P_CHECK(model_ != nullptr, "Diffusion Policy: Train or Load before making a policy");
  return std::make_unique<DiffusionPolicy>(*this, seed);
}

G2P_REGISTER_LEARNER("diffusion", DiffusionLearner,
                     "Diffusion Policy: a conditional 1-D UNet denoising action sequences (Chi et al. 2023)");

}  // namespace g2p::diffusion
