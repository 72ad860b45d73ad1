// Multi-head attention and Transformer encoder/decoder layers, named as torch.nn's
// (self_attn.in_proj_weight, linear1.weight, norm1.weight, …), batch-first [B, S, E].
//
// Deviation from torch.nn: dropout applies to the residual branches and the feed-forward
// hidden layer, not to the attention probabilities (the fused attention op keeps none).
#pragma once

#include <cstdint>

#include "core/nn/layers.h"
#include "core/random/rng.h"

namespace g2p::nn {

class MultiheadAttention final : public Module {
 public:
  MultiheadAttention(int64_t embed_dim, int64_t heads, Rng& rng);
  // query [B, S, E], key/value [B, L, E]; mask additive, broadcastable to [B, H, S, L].
  Var operator()(const Var& query, const Var& key, const Var& value, const Tensor& mask = Tensor()) const;
  Var in_proj_weight, in_proj_bias;  // [3E, E], [3E]

 private:
  int64_t embed_dim_, heads_;
  Linear out_proj_;
};

struct TransformerOptions {
  int64_t d_model = 256, nhead = 8, dim_feedforward = 1024;
  double dropout = 0.1;
  Activation activation = Activation::kRelu;
  bool norm_first = false;  // pre-norm when true
  double layer_norm_eps = 1e-5;
};

class TransformerEncoderLayer final : public Module {
 public:
  TransformerEncoderLayer(const TransformerOptions& o, Rng& rng);
  Var operator()(const Var& x, const Tensor& mask, Rng& dropout_rng) const { return (*this)(x, Var(), mask, dropout_rng); }
  // DETR's form (and ACT's): `pos` [B or 1, S, E] is added to the queries and keys of every
  // layer's attention, never to the values, so the residual stream carries content only.
  Var operator()(const Var& x, const Var& pos, const Tensor& mask, Rng& dropout_rng) const;

 private:
  Var FeedForward(const Var& x, Rng& r) const;
  TransformerOptions o_;
  MultiheadAttention self_attn_;
  Linear linear1_, linear2_;
  LayerNorm norm1_, norm2_;
};

class TransformerDecoderLayer final : public Module {
 public:
  TransformerDecoderLayer(const TransformerOptions& o, Rng& rng);
  Var operator()(const Var& x, const Var& memory, const Tensor& tgt_mask, const Tensor& memory_mask,
                 Rng& dropout_rng) const {
    return (*this)(x, memory, Var(), Var(), tgt_mask, memory_mask, dropout_rng);
  }
  // DETR's form: `query_pos` is added to the queries (and the self-attention's keys), `memory_pos`
  // to the memory's keys; either may be undefined.
  Var operator()(const Var& x, const Var& memory, const Var& query_pos, const Var& memory_pos, const Tensor& tgt_mask,
                 const Tensor& memory_mask, Rng& dropout_rng) const;

 private:
  Var FeedForward(const Var& x, Rng& r) const;
  TransformerOptions o_;
  MultiheadAttention self_attn_, multihead_attn_;
  Linear linear1_, linear2_;
  LayerNorm norm1_, norm2_, norm3_;
};

}  // namespace g2p::nn
