// Basic layers with PyTorch's default initialisation and parameter names.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/autodiff/ops.h"
#include "core/nn/module.h"

namespace g2p::nn {

// y = x·Wᵀ + b; weight [out, in], bias [out].
class Linear final : public Module {
 public:
  Linear(int64_t in, int64_t out, Rng& rng, bool bias = true);
  Var operator()(const Var& x) const { return g2p::Linear(x, weight, bias); }
  Var weight, bias;
};

// weight [out, in, kh, kw], bias [out].
class Conv2d final : public Module {
 public:
  Conv2d(int64_t in, int64_t out, int kernel, Rng& rng, Conv2dArgs args = {}, bool bias = true);
  Var operator()(const Var& x) const { return g2p::Conv2d(x, weight, bias, args_); }
  Var weight, bias;

 private:
  Conv2dArgs args_;
};

// weight [out, in, k], bias [out].
class Conv1d final : public Module {
 public:
  Conv1d(int64_t in, int64_t out, int kernel, Rng& rng, int stride = 1, int padding = 0, int dilation = 1,
         bool bias = true);
  Var operator()(const Var& x) const { return g2p::Conv1d(x, weight, bias, stride_, padding_, dilation_); }
  Var weight, bias;

 private:
  int stride_, padding_, dilation_;
};

// weight [in, out, k] (PyTorch's layout), bias [out].
class ConvTranspose1d final : public Module {
 public:
  ConvTranspose1d(int64_t in, int64_t out, int kernel, Rng& rng, int stride = 1, int padding = 0,
                  int output_padding = 0, bool bias = true);
  Var operator()(const Var& x) const {
    return g2p::ConvTranspose1d(x, weight, bias, stride_, padding_, output_padding_, 1);
  }
  Var weight, bias;

 private:
  int stride_, padding_, output_padding_;
};

class LayerNorm final : public Module {
 public:
  explicit LayerNorm(int64_t features, double eps = 1e-5);
  Var operator()(const Var& x) const { return g2p::LayerNorm(x, weight, bias, eps_); }
  Var weight, bias;

 private:
  double eps_;
};

class GroupNorm final : public Module {
 public:
  GroupNorm(int groups, int64_t channels, double eps = 1e-5);
  Var operator()(const Var& x) const { return g2p::GroupNorm(x, groups_, weight, bias, eps_); }
  Var weight, bias;

 private:
  int groups_;
  double eps_;
};

// weight [vocab, dim] ~ N(0, 1).
class Embedding final : public Module {
 public:
  Embedding(int64_t vocab, int64_t dim, Rng& rng);
  Var operator()(const std::vector<int64_t>& ids, const Shape& ids_shape) const {
    return g2p::Embedding(weight, ids, ids_shape);
  }
  Var weight;
};

enum class Activation { kRelu, kGelu, kMish, kSilu, kTanh };
Var Activate(Activation a, const Var& x);
Activation ParseActivation(const std::string& name);  // "relu", "gelu", ...

// Linear layers with an activation between them, named as a torch.nn.Sequential of
// (Linear, activation, Linear, …): "0.weight", "2.weight", ….
class MLP final : public Module {
 public:
  MLP(const std::vector<int64_t>& sizes, Rng& rng, Activation act = Activation::kRelu);
  Var operator()(const Var& x) const;

 private:
  std::vector<std::unique_ptr<Linear>> layers_;
  Activation act_;
};

// Feature-wise linear modulation as in diffusion_policy's ConditionalResidualBlock1D:
// [scale, bias] = cond_encoder(cond) with cond_encoder = Sequential(Mish, Linear(cond, 2C)),
// then y = scale ⊙ x + bias over x [N, C, *].
class FiLM final : public Module {
 public:
  FiLM(int64_t cond_dim, int64_t channels, Rng& rng);
  Var operator()(const Var& x, const Var& cond) const { return Modulate(x, Embed(cond)); }
  Var Embed(const Var& cond) const;                        // [N, 2C] = Linear(Mish(cond))
  Var Modulate(const Var& x, const Var& embed) const;      // scale ⊙ x + shift
  const Linear& projection() const { return proj_; }

 private:
  int64_t channels_;
  Linear proj_;  // registered as "cond_encoder.1"
  Container cond_encoder_;
};

}  // namespace g2p::nn
