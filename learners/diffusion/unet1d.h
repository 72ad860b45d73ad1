// The 1-D temporal UNet of Diffusion Policy (real-stanford/diffusion_policy,
// model/diffusion/conditional_unet1d.py and conv1d_components.py), module for module and with its
// state-dict names, so a checkpoint loads into the original unchanged:
//   Conv1dBlock                Conv1d(k, padding k/2) → GroupNorm(8) → Mish
//   ConditionalResidualBlock1D Conv1dBlock → FiLM (scale and bias from Mish → Linear of the
//                              conditioning) → Conv1dBlock, + a 1×1 residual conv where the
//                              width changes
//   ConditionalUnet1D          diffusion-step embedding (sinusoidal → Linear → Mish → Linear),
//                              concatenated with the global (observation) conditioning; down
//                              levels of two blocks and a stride-2 conv, two mid blocks, up
//                              levels over the skip connections with a transposed conv, a final
//                              Conv1dBlock and 1×1 conv.
// As in the original, the up path consumes all skips but the first level's.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/nn/layers.h"

namespace g2p::diffusion {

struct UnetShape {
  int64_t input_dim = 7;         // action dimensions
  int64_t global_cond_dim = 0;   // the observation conditioning
  int64_t step_embed_dim = 128;  // diffusion_step_embed_dim
  std::vector<int64_t> down_dims = {64, 128, 256};
  int kernel = 5, groups = 8;
};

class Conv1dBlock final : public Module {
 public:
  Conv1dBlock(int64_t in, int64_t out, int kernel, int groups, Rng& rng);
  Var operator()(const Var& x) const { return Mish(norm_(conv_(x))); }

 private:
  nn::Conv1d conv_;
  nn::GroupNorm norm_;
  Container block_;
};

class ConditionalResidualBlock1D final : public Module {
 public:
  ConditionalResidualBlock1D(int64_t in, int64_t out, int64_t cond_dim, int kernel, int groups, Rng& rng);
  Var operator()(const Var& x, const Var& cond) const { return Forward(x, film_.Embed(cond)); }
  // With the FiLM vector given ([B, 2·out]: see ConditionalUnet1D::Bind).
  Var Forward(const Var& x, const Var& embed) const;
  const nn::FiLM& film() const { return film_; }

 private:
  Conv1dBlock first_, second_;
  Container blocks_;
  nn::FiLM film_;  // "cond_encoder.1"
  std::unique_ptr<nn::Conv1d> residual_;
};

// "Sinusoidal position embedding" of the diffusion step, [B] → [B, dim]: sin then cos of
// t·10000^(−i/(dim/2 − 1)).
Tensor SinusoidalEmbedding(const std::vector<int64_t>& t, int64_t dim);

// The conditioning's constant part folded in (a sampler's observation is fixed over its steps;
// only the step embedding changes): per block, the FiLM weight's step columns, contiguous, and
// W_obs·Mish(c_obs) + b, computed once. Mish acts per element, so the split is exact.
struct BoundConditioning {
  std::vector<Tensor> step_weights;  // per block [2C, step_embed_dim]
  std::vector<Var> constant;         // per block [B, 2C] (B = 1 without a global conditioning)
};

class ConditionalUnet1D final : public Module {
 public:
  ConditionalUnet1D(const UnetShape& shape, Rng& rng);
  // sample [B, T, input_dim] (T divisible by 2^(levels−1)), one diffusion step per row,
  // global_cond [B, global_cond_dim] → ε̂ [B, T, input_dim].
  Var operator()(const Var& sample, const std::vector<int64_t>& timesteps, const Var& global_cond) const;
  // The same for samples [B, T, input_dim] under a bound conditioning (inference: one diffusion
  // step for all rows).
  BoundConditioning Bind(const Var& global_cond) const;  // global_cond [B, global_cond_dim]
  Var operator()(const Var& sample, int64_t timestep, const BoundConditioning& bound) const;
  const UnetShape& shape() const { return shape_; }

 private:
  struct Level {
    std::unique_ptr<ConditionalResidualBlock1D> first, second;
    std::unique_ptr<nn::Conv1d> down;              // Downsample1d.conv: k 3, stride 2, padding 1
    std::unique_ptr<nn::ConvTranspose1d> up;       // Upsample1d.conv: k 4, stride 2, padding 1
    std::unique_ptr<Container> modules, resample;  // "i" and "i.2"
  };
  Var Step(const std::vector<int64_t>& timesteps) const;  // [B, step_embed_dim]
  // The network given each block's FiLM vector by its index in forward order.
  Var Run(const Var& sample, const std::function<Var(size_t)>& embed_of) const;
  std::vector<const ConditionalResidualBlock1D*> blocks_;  // forward order
  UnetShape shape_;
  nn::Linear step_in_, step_out_;
  Container step_encoder_, down_container_, mid_container_, up_container_, final_container_;
  std::vector<Level> down_, up_;
  std::unique_ptr<ConditionalResidualBlock1D> mid_[2];
  std::unique_ptr<Conv1dBlock> final_block_;
  std::unique_ptr<nn::Conv1d> final_conv_;
};

}  // namespace g2p::diffusion
