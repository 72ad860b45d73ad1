// The ACT network and its loss.
#include "learners/act/act_model.h"

#include "core/autodiff/ops.h"
#include "core/util/check.h"

namespace g2p::act {
namespace {

nn::TransformerOptions LayerOptions(const ActShape& s) {
  nn::TransformerOptions o;
  o.d_model = s.d_model;
  o.nhead = s.heads;
  o.dim_feedforward = s.feedforward;
  o.dropout = s.dropout;
  return o;  // post-norm and ReLU, as the original ACT (pre_norm = False)
}

// A learned [S, d] embedding as [1, S, d], broadcast over the batch. As in DETR and ACT, the
// layers add it to their attention's queries and keys, not to the tokens: added once to the
// input, N(0, 1) positions (norm ≈ √d) swamp the projected content in the residual stream and
// the policy learns to ignore its observations.
Var Positions(const Var& pos) { return Reshape(pos, {1, pos.size(0), pos.size(1)}); }

// A [d] vector repeated for every batch row: [B, 1, d].
Var Repeat(const Var& v, int64_t b) {
  return Constant(Tensor::Zeros({b, 1, v.size(0)})) + Reshape(v, {1, 1, v.size(0)});
}

}  // namespace

ActModel::ActModel(const ActShape& s, Rng& rng)
    : shape_(s),
      vae_state_proj_(learners::kProprioDim, s.d_model, rng),
      vae_action_proj_(kActionDim, s.d_model, rng),
      vae_latent_out_(s.d_model, 2 * s.latent, rng),
      state_proj_(learners::kProprioDim, s.d_model, rng),
      latent_proj_(s.latent, s.d_model, rng),
      image_proj_(s.channels, s.d_model, rng),
      action_head_(s.d_model, kActionDim, rng) {
  const nn::TransformerOptions o = LayerOptions(s);
  for (int64_t i = 0; i < s.vae_layers; ++i) {
    vae_layers_.push_back(std::make_unique<nn::TransformerEncoderLayer>(o, rng));
    vae_container_.Adopt(std::to_string(i), vae_layers_.back().get());
  }
  for (int64_t i = 0; i < s.encoder_layers; ++i) {
    encoder_layers_.push_back(std::make_unique<nn::TransformerEncoderLayer>(o, rng));
    encoder_container_.Adopt(std::to_string(i), encoder_layers_.back().get());
  }
  for (int64_t i = 0; i < s.decoder_layers; ++i) {
    decoder_layers_.push_back(std::make_unique<nn::TransformerDecoderLayer>(o, rng));
    decoder_container_.Adopt(std::to_string(i), decoder_layers_.back().get());
  }
  RegisterModule("vae_encoder", &vae_container_);
  RegisterModule("encoder", &encoder_container_);
  RegisterModule("decoder", &decoder_container_);
  const int64_t extra = (s.affordance ? s.injection.tokens() : 0) + 2 * s.keypoints + (s.state_dim > 0 ? 1 : 0);
  const auto normal = [&](Shape shape) {  // LeRobot: nn.Embedding's N(0, 1) for learned positions
    Tensor t = Tensor::Empty(shape);
    rng.FillNormal(t, 0.0, 1.0);
    return t;
  };
  vae_cls_ = RegisterParameter("vae_encoder_cls_embed", normal({s.d_model}));
  vae_pos_ = RegisterParameter("vae_encoder_pos_embed", normal({2 + s.chunk, s.d_model}));
  encoder_pos_ = RegisterParameter("encoder_pos_embed", normal({2 + s.image_tokens + extra, s.d_model}));
  decoder_queries_ = RegisterParameter("decoder_pos_embed", normal({s.chunk, s.d_model}));
  RegisterModule("vae_encoder_robot_state_input_proj", &vae_state_proj_);
  RegisterModule("vae_encoder_action_input_proj", &vae_action_proj_);
  RegisterModule("vae_encoder_latent_output_proj", &vae_latent_out_);
  RegisterModule("encoder_robot_state_input_proj", &state_proj_);
  RegisterModule("encoder_latent_input_proj", &latent_proj_);
  RegisterModule("encoder_img_feat_input_proj", &image_proj_);
  RegisterModule("action_head", &action_head_);
  if (s.state_dim > 0) {
    state_token_proj_ = std::make_unique<nn::Linear>(s.state_dim, s.d_model, rng);
    RegisterModule("encoder_env_state_input_proj", state_token_proj_.get());
  }
  if (s.keypoints > 0) {
    const char* names[2] = {"encoder_keypoints_policy", "encoder_keypoints_wrist"};
    for (int c = 0; c < 2; ++c) {
      keypoints_[c] = std::make_unique<learners::SpatialKeypoints>(s.channels, s.keypoints, rng);
      RegisterModule(names[c], keypoints_[c].get());
    }
    keypoint_proj_ = std::make_unique<nn::Linear>(3, s.d_model, rng);  // (x, y, camera)
    RegisterModule("encoder_keypoint_input_proj", keypoint_proj_.get());
  }
  if (s.affordance) {
    affordance_proj_ = std::make_unique<nn::Linear>(affordance::kTokenWidth, s.d_model, rng);
    injection_ = std::make_unique<affordance::AffordanceInjection>(s.channels, s.injection, rng);
    RegisterModule("encoder_affordance_input_proj", affordance_proj_.get());
    RegisterModule("affordance", injection_.get());
  }
}

Var ActModel::Latent(const ActBatch& b, const Tensor& noise, Rng& dropout_rng, Var* mu, Var* logvar) const {
  const int64_t n = b.proprio.size(0), d = shape_.d_model, h = shape_.chunk;
  if (!training()) return Constant(Tensor::Zeros({n, shape_.latent}));
  // [CLS, proprio, a_1 … a_H]; padded chunk steps are masked out of the attention.
  Var x = Concat(std::vector<Var>{Repeat(vae_cls_, n), Reshape(vae_state_proj_(Var(b.proprio)), {n, 1, d}),
                                  vae_action_proj_(Var(b.actions))},
                 1);
  Tensor mask = Tensor::Zeros({n, 1, 1, 2 + h});
  for (int64_t i = 0; i < n; ++i)
    for (int64_t t = 0; t < h; ++t)
      if (b.action_pad.data()[i * h + t] > 0.5f) mask.data()[i * (2 + h) + 2 + t] = -1e9f;
  for (const auto& layer : vae_layers_) x = (*layer)(x, Positions(vae_pos_), mask, dropout_rng);
  const Var stats = vae_latent_out_(Reshape(Slice(x, 1, 0, 1), {n, d}));  // [B, 2·latent]
  *mu = Slice(stats, 1, 0, shape_.latent);
  *logvar = Slice(stats, 1, shape_.latent, 2 * shape_.latent);
  return *mu + Exp(Scale(*logvar, 0.5)) * Constant(noise);  // reparameterisation
}

Var ActModel::Keypoints(const Tensor& features, int camera) const {
  return learners::KeypointTokens(*keypoints_[camera], *keypoint_proj_, features, camera);  // [B, K, d]
}

ActOutput ActModel::operator()(const ActBatch& b, const Tensor& noise, Rng& dropout_rng) const {
  const int64_t n = b.proprio.size(0), d = shape_.d_model;
  ActOutput out;
  const Var z = Latent(b, noise, dropout_rng, &out.mu, &out.logvar);
  std::vector<Var> tokens = {Reshape(latent_proj_(z), {n, 1, d}), Reshape(state_proj_(Var(b.proprio)), {n, 1, d})};
  if (shape_.image_tokens > 0) tokens.push_back(image_proj_(Var(b.tokens)));
  if (state_token_proj_) tokens.push_back(Reshape((*state_token_proj_)(Var(b.state)), {n, 1, d}));
  if (shape_.keypoints > 0) {
    tokens.push_back(Keypoints(b.policy_features, 0));
    tokens.push_back(Keypoints(b.wrist_features, 1));
  }
  if (injection_)
    tokens.push_back((*affordance_proj_)(injection_->Tokens(Var(b.policy_features), &out.peaks, &out.subgoal)));
  const Var pos = Positions(encoder_pos_), queries = Positions(decoder_queries_);
  Var memory = Concat(tokens, 1);
  for (const auto& layer : encoder_layers_) memory = (*layer)(memory, pos, Tensor(), dropout_rng);
  Var x = Constant(Tensor::Zeros({n, shape_.chunk, d}));
  for (const auto& layer : decoder_layers_) x = (*layer)(x, memory, queries, pos, Tensor(), Tensor(), dropout_rng);
  out.actions = action_head_(x);  // [B, H, 7]
  return out;
}

ActLoss ActLossOf(const ActOutput& out, const ActBatch& b, double kl_weight) {
  const int64_t n = b.actions.size(0), h = b.actions.size(1);
  // Padded steps hold copies of the last action (finite), so a mask multiply is safe here.
  Tensor keep = Tensor::Empty({n, h, 1});
  double kept = 0;
  for (int64_t i = 0; i < n * h; ++i) kept += keep.data()[i] = 1.0f - b.action_pad.data()[i];
  ActLoss l;
  l.l1 = Scale(Sum(Abs(out.actions - Constant(b.actions)) * Constant(keep)), 1.0 / (std::max(1.0, kept) * kActionDim));
  // KL(N(μ, σ²) ‖ N(0, 1)) summed over latent dimensions, averaged over the batch.
  const Var kl_terms = AddScalar(out.logvar - out.mu * out.mu - Exp(out.logvar), 1.0);
  l.kl = Scale(Sum(kl_terms), -0.5 / static_cast<double>(n));
  l.total = l.l1 + Scale(l.kl, kl_weight);
  return l;
}

}  // namespace g2p::act
