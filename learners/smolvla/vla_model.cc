// The SmolVLA-like network: LLaMA blocks for the prefix and the action expert, the block-causal
// masks, the time embedding and the flow-matching loss.
#include "learners/smolvla/vla_model.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/smolvla/vocabulary.h"

namespace g2p::smolvla {
namespace {

constexpr double kRmsEps = 1e-5;  // SmolVLM2's rms_norm_eps
constexpr float kBlocked = -std::numeric_limits<float>::infinity();

}  // namespace

int64_t IntermediateSize(int64_t hidden, int64_t multiplier, int64_t multiple_of) {
  const int64_t h = multiplier * (2 * hidden / 3);
  return multiple_of * ((h + multiple_of - 1) / multiple_of);
}

// A LLaMA decoder block as SmolVLM's text model has it (no biases): input RMS norm, q/k/v/o
// projections, post-attention RMS norm, SwiGLU MLP. The attention itself is the caller's: the
// prefix, joint and cross layers differ in what they attend to. kv_in is the width the key and
// value projections read (the block's own hidden size, or the prefix's key width for an
// expert's cross-attention layer).
class LlamaLayer final : public Module {
 public:
  LlamaLayer(int64_t hidden, int64_t attention, int64_t kv_in, Rng& rng)
      : q_proj(hidden, attention, rng, false),
        k_proj(kv_in, attention, rng, false),
        v_proj(kv_in, attention, rng, false),
        o_proj_(attention, hidden, rng, false),
        gate_proj_(hidden, IntermediateSize(hidden), rng, false),
        up_proj_(hidden, IntermediateSize(hidden), rng, false),
        down_proj_(IntermediateSize(hidden), hidden, rng, false) {
    input_norm_ = RegisterParameter("input_layernorm.weight", Tensor::Full({hidden}, 1.0f));
    post_norm_ = RegisterParameter("post_attention_layernorm.weight", Tensor::Full({hidden}, 1.0f));
    RegisterModule("self_attn.q_proj", &q_proj);
    RegisterModule("self_attn.k_proj", &k_proj);
    RegisterModule("self_attn.v_proj", &v_proj);
    RegisterModule("self_attn.o_proj", &o_proj_);
    RegisterModule("mlp.gate_proj", &gate_proj_);
    RegisterModule("mlp.up_proj", &up_proj_);
    RegisterModule("mlp.down_proj", &down_proj_);
  }
  Var Norm(const Var& x) const { return RmsNorm(x, input_norm_, kRmsEps); }
  // x + o(attended), then + MLP(norm(·)).
  Var Finish(const Var& x, const Var& attended) const {
    const Var h = x + o_proj_(attended);
    const Var n = RmsNorm(h, post_norm_, kRmsEps);
    return h + down_proj_(Silu(gate_proj_(n)) * up_proj_(n));
  }
  nn::Linear q_proj, k_proj, v_proj;

 private:
  nn::Linear o_proj_, gate_proj_, up_proj_, down_proj_;
  Var input_norm_, post_norm_;
};

VlaModel::VlaModel(const VlaShape& s, Rng& rng)
    : shape_(s),
      embed_tokens_(s.vocabulary, s.width, rng),
      image_proj_(s.channels, s.width, rng),
      state_proj_(s.state_dim, s.width, rng),
      action_in_proj_(s.action_dim, s.expert_hidden(), rng),
      action_out_proj_(s.expert_hidden(), s.action_dim, rng),
      action_time_mlp_in_(2 * s.expert_hidden(), s.expert_hidden(), rng),
      action_time_mlp_out_(s.expert_hidden(), s.expert_hidden(), rng) {
  G2P_CHECK(s.width % s.heads == 0 && (s.width / s.heads) % 2 == 0, s.width, s.heads);
  G2P_CHECK(s.expert_hidden() >= 2 && s.expert_hidden() % 2 == 0, s.expert_hidden());
  // The expert's queries, keys and values have the prefix's heads and head width (the joint
  // layers concatenate the two's keys); only its hidden size is narrower.
  for (int64_t l = 0; l < s.layers; ++l) {
    vlm_layers_.push_back(std::make_unique<LlamaLayer>(s.width, s.width, s.width, rng));
    vlm_container_.Adopt(std::to_string(l), vlm_layers_.back().get());
    const int64_t kv_in = Joint(l) ? s.expert_hidden() : s.width;
    expert_layers_.push_back(std::make_unique<LlamaLayer>(s.expert_hidden(), s.width, kv_in, rng));
    expert_container_.Adopt(std::to_string(l), expert_layers_.back().get());
  }
  RegisterModule("vlm.layers", &vlm_container_);
  RegisterModule("expert.layers", &expert_container_);
  Tensor embedding = embed_tokens_.weight.value();  // shares the parameter's storage
  rng.FillNormal(embedding, 0.0, 0.02);              // transformers' initializer_range
  RegisterModule("vlm.embed_tokens", &embed_tokens_);
  const int64_t image_tokens = s.image_tokens + 2 * s.keypoints;
  Tensor pos = Tensor::Empty({image_tokens, s.width});
  rng.FillNormal(pos, 0.0, 0.02);
  // Where each image token comes from (SigLIP's own position embeddings, which ours lack).
  image_pos_ = RegisterParameter("image_pos_embed", pos);
  expert_norm_ = RegisterParameter("expert.norm.weight", Tensor::Full({s.expert_hidden()}, 1.0f));
  RegisterModule("image_proj", &image_proj_);
  RegisterModule("state_proj", &state_proj_);
  RegisterModule("action_in_proj", &action_in_proj_);
  RegisterModule("action_out_proj", &action_out_proj_);
  RegisterModule("action_time_mlp_in", &action_time_mlp_in_);
  RegisterModule("action_time_mlp_out", &action_time_mlp_out_);
  if (s.keypoints > 0) {
    const char* names[2] = {"keypoints_policy", "keypoints_wrist"};
    for (int c = 0; c < 2; ++c) {
      keypoints_[c] = std::make_unique<learners::SpatialKeypoints>(s.channels, s.keypoints, rng);
      RegisterModule(names[c], keypoints_[c].get());
    }
    keypoint_proj_ = std::make_unique<nn::Linear>(3, s.width, rng);  // (u, v, camera)
    RegisterModule("keypoint_proj", keypoint_proj_.get());
  }
  if (s.affordance) {
    affordance_proj_ = std::make_unique<nn::Linear>(affordance::kTokenWidth, s.width, rng);
    injection_ = std::make_unique<affordance::AffordanceInjection>(s.channels, s.injection, rng);
    RegisterModule("affordance_proj", affordance_proj_.get());
    RegisterModule("affordance", injection_.get());
  }
}

VlaModel::~VlaModel() = default;

Var VlaModel::Keypoints(const Tensor& features, int camera) const {
  return learners::KeypointTokens(*keypoints_[camera], *keypoint_proj_, features, camera);
}

// The prefix tokens [images, language, state, affordance] with SmolVLA's block flags (att: 1
// opens a block that earlier tokens cannot see) and which tokens are real.
Var VlaModel::Embed(const VlaBatch& b, Tensor* pad, std::vector<int64_t>* att, VlaPrefix* prefix) const {
  const int64_t n = b.state.size(0), d = shape_.width;
  const double scale = std::sqrt(static_cast<double>(d));  // SmolVLA scales image and word embeddings by √d
  std::vector<Var> images;
  if (shape_.image_tokens > 0) images.push_back(image_proj_(Var(b.tokens)));
  if (shape_.keypoints > 0) {
    images.push_back(Keypoints(b.policy_features, 0));
    images.push_back(Keypoints(b.wrist_features, 1));
  }
  const int64_t n_img = shape_.image_tokens + 2 * shape_.keypoints;
  std::vector<Var> parts;
  if (n_img > 0)
    parts.push_back(Scale(Concat(images, 1), scale) + Reshape(image_pos_, {1, n_img, d}));
  int64_t words = 0;
  for (const auto& w : b.words) words = std::max<int64_t>(words, static_cast<int64_t>(w.size()));
  std::vector<int64_t> ids(n * words, kPadId);
  for (int64_t i = 0; i < n; ++i) std::copy(b.words[i].begin(), b.words[i].end(), ids.begin() + i * words);
  if (words > 0) parts.push_back(Scale(embed_tokens_(ids, {n, words}), scale));
  parts.push_back(Reshape(state_proj_(Var(b.state)), {n, 1, d}));
  int64_t n_aff = 0;
  if (injection_) {
    parts.push_back((*affordance_proj_)(injection_->Tokens(Var(b.policy_features), &prefix->peaks, &prefix->subgoal)));
    n_aff = parts.back().size(1);
  }
  const int64_t len = n_img + words + 1 + n_aff;
  att->assign(len, 0);
  (*att)[n_img + words] = 1;  // the state (and the affordance tokens after it) form the second block
  *pad = Tensor::Full({n, len}, 1.0f);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = static_cast<int64_t>(b.words[i].size()); j < words; ++j) pad->data()[i * len + n_img + j] = 0.0f;
  return Concat(parts, 1);
}

namespace {

// SmolVLA's make_att_2d_masks as an additive mask [B, 1, P, P]: q sees k when
// cumsum(att)[k] ≤ cumsum(att)[q] and both are real tokens. Also each token's position
// (cumsum(pad) − 1: padding does not advance it) and each sample's count of real tokens.
Tensor PrefixMask(const Tensor& pad, const std::vector<int64_t>& att, std::vector<int64_t>* positions,
                  std::vector<int64_t>* valid) {
  const int64_t n = pad.size(0), len = pad.size(1);
  std::vector<int64_t> block(len);
  for (int64_t j = 0, c = 0; j < len; ++j) block[j] = c += att[j];
  Tensor mask = Tensor::Full({n, 1, len, len}, kBlocked);
  positions->assign(n * len, 0);
  valid->assign(n, 0);
  for (int64_t i = 0; i < n; ++i) {
    const float* real = pad.data() + i * len;
    for (int64_t j = 0; j < len; ++j) {
      (*positions)[i * len + j] = std::max<int64_t>(0, (*valid)[i] + static_cast<int64_t>(real[j]) - 1);
      (*valid)[i] += static_cast<int64_t>(real[j]);
    }
    for (int64_t q = 0; q < len; ++q)
      for (int64_t k = 0; k < len; ++k)
        if (real[q] > 0 && real[k] > 0 && block[k] <= block[q]) mask.data()[(i * len + q) * len + k] = 0.0f;
  }
  return mask;
}

// The actions' masks. Joint layers [B, 1, H, P + H]: the real prefix and the actions up to their
// own (SmolVLA's suffix opens a block per action). Cross layers [B, 1, 1, P]: the real prefix.
void ActionMasks(const Tensor& pad, int64_t h, Tensor* joint, Tensor* cross) {
  const int64_t n = pad.size(0), len = pad.size(1);
  *joint = Tensor::Full({n, 1, h, len + h}, kBlocked);
  *cross = Tensor::Full({n, 1, 1, len}, kBlocked);
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t k = 0; k < len; ++k)
      if (pad.data()[i * len + k] > 0) {
        cross->data()[i * len + k] = 0.0f;
        for (int64_t q = 0; q < h; ++q) joint->data()[(i * h + q) * (len + h) + k] = 0.0f;
      }
    for (int64_t q = 0; q < h; ++q)
      for (int64_t k = 0; k <= q; ++k) joint->data()[(i * h + q) * (len + h) + len + k] = 0.0f;
  }
}

// The actions' positions: after each sample's real prefix (joint layers) or from 0 (cross layers).
std::vector<int64_t> ActionPositions(const std::vector<int64_t>& valid, int64_t chunk, bool after_prefix) {
  std::vector<int64_t> out;
  for (const int64_t v : valid)
    for (int64_t q = 0; q < chunk; ++q) out.push_back((after_prefix ? v : 0) + q);
  return out;
}

}  // namespace

VlaPrefix VlaModel::Prefix(const VlaBatch& b) const {
  VlaPrefix p;
  std::vector<int64_t> att, positions;
  Var x = Embed(b, &p.pad, &att, &p);
  const Tensor mask = PrefixMask(p.pad, att, &positions, &p.valid);
  const int heads = static_cast<int>(shape_.heads);
  const int64_t head_dim = shape_.width / shape_.heads;
  ActionMasks(p.pad, shape_.chunk, &p.joint_mask, &p.cross_mask);
  p.joint_rope = MakeRopeTable<float>(ActionPositions(p.valid, shape_.chunk, true), head_dim);
  p.cross_rope = MakeRopeTable<float>(ActionPositions(p.valid, shape_.chunk, false), head_dim);
  const RopeTable<float> rope = MakeRopeTable<float>(positions, head_dim);
  for (int64_t l = 0; l < shape_.layers; ++l) {
    const LlamaLayer& layer = *vlm_layers_[l];
    const Var h = layer.Norm(x);
    const Var k = Rope(layer.k_proj(h), rope, heads), v = layer.v_proj(h);
    if (Joint(l)) {
      p.keys.push_back(k);
      p.values.push_back(v);
    } else {  // the expert's cross-attention reads the prefix's keys and values through its own projections
      p.keys.push_back(expert_layers_[l]->k_proj(k));
      p.values.push_back(expert_layers_[l]->v_proj(v));
    }
    // The last layer's output feeds nothing (only its keys and values are read), so it is skipped.
    if (l + 1 < shape_.layers) x = layer.Finish(x, Attention(Rope(layer.q_proj(h), rope, heads), k, v, heads, mask));
  }
  return p;
}

// SmolVLA's embed_suffix: the noisy actions projected, concatenated with the time's sine-cosine
// embedding (periods min_period … max_period), through Linear → SiLU → Linear.
Var VlaModel::Suffix(const Var& x_t, const std::vector<double>& t) const {
  const int64_t n = x_t.size(0), h = x_t.size(1), e = shape_.expert_hidden(), half = e / 2;
  Tensor time = Tensor::Empty({n, h, e});
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < half; ++j) {
      const double fraction = half > 1 ? static_cast<double>(j) / static_cast<double>(half - 1) : 0.0;
      const double period = shape_.min_period * std::pow(shape_.max_period / shape_.min_period, fraction);
      const double angle = t[i] * 2.0 * std::numbers::pi / period;
      for (int64_t k = 0; k < h; ++k) {
        time.data()[(i * h + k) * e + j] = static_cast<float>(std::sin(angle));
        time.data()[(i * h + k) * e + half + j] = static_cast<float>(std::cos(angle));
      }
    }
  const Var fused = action_time_mlp_in_(Concat(std::vector<Var>{action_in_proj_(x_t), Constant(time)}, 2));
  return action_time_mlp_out_(Silu(fused));
}

Var VlaModel::Velocity(const VlaPrefix& p, const Var& x_t, const std::vector<double>& t) const {
  Var y = Suffix(x_t, t);
  G2P_CHECK(y.size(1) == shape_.chunk, y.size(1), shape_.chunk);
  const Tensor &joint = p.joint_mask, &cross = p.cross_mask;
  const int heads = static_cast<int>(shape_.heads);
  for (int64_t l = 0; l < shape_.layers; ++l) {
    const LlamaLayer& layer = *expert_layers_[l];
    const Var hn = layer.Norm(y);
    Var attended;
    if (Joint(l)) {
      const Var q = Rope(layer.q_proj(hn), p.joint_rope, heads);
      const Var k = Concat(std::vector<Var>{p.keys[l], Rope(layer.k_proj(hn), p.joint_rope, heads)}, 1);
      const Var v = Concat(std::vector<Var>{p.values[l], layer.v_proj(hn)}, 1);
      attended = Attention(q, k, v, heads, joint);
    } else {
      attended = Attention(Rope(layer.q_proj(hn), p.cross_rope, heads), p.keys[l], p.values[l], heads, cross);
    }
    y = layer.Finish(y, attended);
  }
  return action_out_proj_(RmsNorm(y, expert_norm_, kRmsEps));
}

Tensor VlaModel::Sample(const VlaBatch& b, const Tensor& noise, int64_t steps, bool cache, VlaPrefix* prefix_out) const {
  G2P_CHECK(steps > 0, steps);
  NoGradGuard no_grad;
  VlaPrefix p = Prefix(b);
  Tensor x = noise.Clone();
  const double dt = -1.0 / static_cast<double>(steps);
  for (int64_t s = 0; s < steps; ++s) {
    if (!cache && s > 0) p = Prefix(b);
    const std::vector<double> t(x.size(0), 1.0 + static_cast<double>(s) * dt);
    const Tensor v = Velocity(p, Constant(x), t).value().Contiguous();
    for (int64_t i = 0; i < x.numel(); ++i) x.data()[i] += static_cast<float>(dt) * v.data()[i];
  }
  if (prefix_out) *prefix_out = p;
  return x;
}

double FlowTime(double u) {
  return std::pow(u, 1.0 / 1.5) * 0.999 + 0.001;
}

Var FlowMatchingLoss(const Var& v, const Tensor& target, const Tensor& pad, int64_t real_dims) {
  const int64_t n = v.size(0), h = v.size(1), a = v.size(2);
  Tensor weight = Tensor::Zeros({n, h, a});
  double count = 0;
  for (int64_t i = 0; i < n * h; ++i)
    if (pad.data()[i] < 0.5f)
      for (int64_t k = 0; k < real_dims; ++k, ++count) weight.data()[i * a + k] = 1.0f;
  const Var diff = v - Constant(target);
  return Scale(Sum(diff * diff * Constant(weight)), 1.0 / std::max(1.0, count));
}

}  // namespace g2p::smolvla
