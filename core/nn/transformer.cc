// Multi-head attention and Transformer layers (post-norm as torch.nn's default, or pre-norm).
#include "core/nn/transformer.h"

#include "core/util/check.h"

namespace g2p::nn {

MultiheadAttention::MultiheadAttention(int64_t embed_dim, int64_t heads, Rng& rng)
    : embed_dim_(embed_dim), heads_(heads), out_proj_(embed_dim, embed_dim, rng) {
  G2P_CHECK(heads > 0 && embed_dim % heads == 0, embed_dim, heads);
  // torch.nn.MultiheadAttention._reset_parameters: xavier_uniform_ in_proj, zero biases.
  in_proj_weight =
      RegisterParameter("in_proj_weight", XavierUniform({3 * embed_dim, embed_dim}, embed_dim, 3 * embed_dim, rng));
  in_proj_bias = RegisterParameter("in_proj_bias", Tensor::Zeros({3 * embed_dim}));
  out_proj_.bias.mutable_value().Fill(0.0f);
  RegisterModule("out_proj", &out_proj_);
}

Var MultiheadAttention::operator()(const Var& query, const Var& key, const Var& value, const Tensor& mask) const {
  G2P_CHECK(query.dim() == 3 && query.size(2) == embed_dim_, ToString(query.shape()), embed_dim_);
  const int64_t e = embed_dim_;
  Var q, k, v;
  if (query.node() == key.node() && key.node() == value.node()) {
    // Self-attention: one GEMM for all three projections.
    const Var qkv = g2p::Linear(query, in_proj_weight, in_proj_bias);  // [B, S, 3E]
    q = Slice(qkv, 2, 0, e);
    k = Slice(qkv, 2, e, 2 * e);
    v = Slice(qkv, 2, 2 * e, 3 * e);
  } else if (query.node() == key.node()) {
    // Self-attention with positions on queries and keys: one GEMM for both.
    const Var qk = g2p::Linear(query, Slice(in_proj_weight, 0, 0, 2 * e), Slice(in_proj_bias, 0, 0, 2 * e));
    q = Slice(qk, 2, 0, e);
    k = Slice(qk, 2, e, 2 * e);
    v = g2p::Linear(value, Slice(in_proj_weight, 0, 2 * e, 3 * e), Slice(in_proj_bias, 0, 2 * e, 3 * e));
  } else {
    q = g2p::Linear(query, Slice(in_proj_weight, 0, 0, e), Slice(in_proj_bias, 0, 0, e));
    k = g2p::Linear(key, Slice(in_proj_weight, 0, e, 2 * e), Slice(in_proj_bias, 0, e, 2 * e));
    v = g2p::Linear(value, Slice(in_proj_weight, 0, 2 * e, 3 * e), Slice(in_proj_bias, 0, 2 * e, 3 * e));
  }
  return out_proj_(Attention(q, k, v, static_cast<int>(heads_), mask));  // [B, S, E]
}

namespace {

// dropout(linear2(dropout(act(linear1(x))))), the feed-forward half of every layer.
Var FeedForwardBlock(const Linear& l1, const Linear& l2, const TransformerOptions& o, bool training, const Var& x,
                     Rng& r) {
  return Dropout(l2(Dropout(Activate(o.activation, l1(x)), o.dropout, r, training)), o.dropout, r, training);
}

}  // namespace

TransformerEncoderLayer::TransformerEncoderLayer(const TransformerOptions& o, Rng& rng)
    : o_(o),
      self_attn_(o.d_model, o.nhead, rng),
      linear1_(o.d_model, o.dim_feedforward, rng),
      linear2_(o.dim_feedforward, o.d_model, rng),
      norm1_(o.d_model, o.layer_norm_eps),
      norm2_(o.d_model, o.layer_norm_eps) {
  RegisterModule("self_attn", &self_attn_);
  RegisterModule("linear1", &linear1_);
  RegisterModule("linear2", &linear2_);
  RegisterModule("norm1", &norm1_);
  RegisterModule("norm2", &norm2_);
}

Var TransformerEncoderLayer::FeedForward(const Var& x, Rng& r) const {
  return FeedForwardBlock(linear1_, linear2_, o_, training(), x, r);
}

namespace {

Var WithPos(const Var& x, const Var& pos) { return pos.defined() ? x + pos : x; }

}  // namespace

Var TransformerEncoderLayer::operator()(const Var& x, const Var& pos, const Tensor& mask, Rng& r) const {
  auto sa = [&](const Var& h) {
    const Var qk = WithPos(h, pos);
    return Dropout(self_attn_(qk, qk, h, mask), o_.dropout, r, training());
  };
  if (o_.norm_first) {
    const Var h = x + sa(norm1_(x));
    return h + FeedForward(norm2_(h), r);
  }
  const Var h = norm1_(x + sa(x));
  return norm2_(h + FeedForward(h, r));
}

TransformerDecoderLayer::TransformerDecoderLayer(const TransformerOptions& o, Rng& rng)
    : o_(o),
      self_attn_(o.d_model, o.nhead, rng),
      multihead_attn_(o.d_model, o.nhead, rng),
      linear1_(o.d_model, o.dim_feedforward, rng),
      linear2_(o.dim_feedforward, o.d_model, rng),
      norm1_(o.d_model, o.layer_norm_eps),
      norm2_(o.d_model, o.layer_norm_eps),
      norm3_(o.d_model, o.layer_norm_eps) {
  RegisterModule("self_attn", &self_attn_);
  RegisterModule("multihead_attn", &multihead_attn_);
  RegisterModule("linear1", &linear1_);
  RegisterModule("linear2", &linear2_);
  RegisterModule("norm1", &norm1_);
  RegisterModule("norm2", &norm2_);
  RegisterModule("norm3", &norm3_);
}

Var TransformerDecoderLayer::FeedForward(const Var& x, Rng& r) const {
  return FeedForwardBlock(linear1_, linear2_, o_, training(), x, r);
}

Var TransformerDecoderLayer::operator()(const Var& x, const Var& memory, const Var& query_pos, const Var& memory_pos,
                                        const Tensor& tgt_mask, const Tensor& memory_mask, Rng& r) const {
  auto sa = [&](const Var& h) {
    const Var qk = WithPos(h, query_pos);
    return Dropout(self_attn_(qk, qk, h, tgt_mask), o_.dropout, r, training());
  };
  auto ca = [&](const Var& h) {
    return Dropout(multihead_attn_(WithPos(h, query_pos), WithPos(memory, memory_pos), memory, memory_mask), o_.dropout,
                   r, training());
  };
  if (o_.norm_first) {
    Var h = x + sa(norm1_(x));
    h = h + ca(norm2_(h));
    return h + FeedForward(norm3_(h), r);
  }
  Var h = norm1_(x + sa(x));
  h = norm2_(h + ca(h));
  return norm3_(h + FeedForward(h, r));
}

}  // namespace g2p::nn
