// Basic layers: PyTorch's default initialisation, parameter names and shapes.
#include "core/nn/layers.h"

#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::nn {
namespace {

Var NoBias() {
  return Var();
}

}  // namespace

Linear::Linear(int64_t in, int64_t out, Rng& rng, bool has_bias) {
  weight = RegisterParameter("weight", KaimingUniformDefault({out, in}, in, rng));
  bias = has_bias ? RegisterParameter("bias", KaimingUniformDefault({out}, in, rng)) : NoBias();
}

Conv2d::Conv2d(int64_t in, int64_t out, int kernel, Rng& rng, Conv2dArgs args, bool has_bias) : args_(args) {
  const int64_t fan_in = in * kernel * kernel;
  weight = RegisterParameter("weight", KaimingUniformDefault({out, in, kernel, kernel}, fan_in, rng));
  bias = has_bias ? RegisterParameter("bias", KaimingUniformDefault({out}, fan_in, rng)) : NoBias();
}

Conv1d::Conv1d(int64_t in, int64_t out, int kernel, Rng& rng, int stride, int padding, int dilation, bool has_bias)
    : stride_(stride), padding_(padding), dilation_(dilation) {
  const int64_t fan_in = in * kernel;
  weight = RegisterParameter("weight", KaimingUniformDefault({out, in, kernel}, fan_in, rng));
  bias = has_bias ? RegisterParameter("bias", KaimingUniformDefault({out}, fan_in, rng)) : NoBias();
}

ConvTranspose1d::ConvTranspose1d(int64_t in, int64_t out, int kernel, Rng& rng, int stride, int padding,
                                 int output_padding, bool has_bias)
    : stride_(stride), padding_(padding), output_padding_(output_padding) {
  // PyTorch computes fan_in from weight.size(1) = out for transposed convolutions.
  const int64_t fan_in = out * kernel;
  weight = RegisterParameter("weight", KaimingUniformDefault({in, out, kernel}, fan_in, rng));
  bias = has_bias ? RegisterParameter("bias", KaimingUniformDefault({out}, fan_in, rng)) : NoBias();
}

LayerNorm::LayerNorm(int64_t features, double eps) : eps_(eps) {
  weight = RegisterParameter("weight", Tensor::Full({features}, 1.0f));
  bias = RegisterParameter("bias", Tensor::Zeros({features}));
}

GroupNorm::GroupNorm(int groups, int64_t channels, double eps) : groups_(groups), eps_(eps) {
  G2P_CHECK(groups > 0 && channels % groups == 0, groups, channels);
  weight = RegisterParameter("weight", Tensor::Full({channels}, 1.0f));
  bias = RegisterParameter("bias", Tensor::Zeros({channels}));
}

Embedding::Embedding(int64_t vocab, int64_t dim, Rng& rng) {
  Tensor w = Tensor::Empty({vocab, dim});
  rng.FillNormal(w, 0.0, 1.0);
  weight = RegisterParameter("weight", w);
}

Var Activate(Activation a, const Var& x) {
  switch (a) {
    case Activation::kRelu:
      return Relu(x);
    case Activation::kGelu:
      return Gelu(x);
    case Activation::kMish:
      return Mish(x);
    case Activation::kSilu:
      return Silu(x);
    case Activation::kTanh:
      return Tanh(x);
  }
  return x;
}

Activation ParseActivation(const std::string& name) {
  if (name == "relu") return Activation::kRelu;
  if (name == "gelu") return Activation::kGelu;
  if (name == "mish") return Activation::kMish;
  if (name == "silu") return Activation::kSilu;
  if (name == "tanh") return Activation::kTanh;
  G2P_FAIL("unknown activation '", name, "'. Available: relu, gelu, mish, silu, tanh.");
}

MLP::MLP(const std::vector<int64_t>& sizes, Rng& rng, Activation act) : act_(act) {
  G2P_CHECK(sizes.size() >= 2, sizes.size());
  for (size_t i = 0; i + 1 < sizes.size(); ++i) {
    layers_.push_back(std::make_unique<Linear>(sizes[i], sizes[i + 1], rng));
    RegisterModule(std::to_string(2 * i), layers_.back().get());
  }
}

Var MLP::operator()(const Var& x) const {
  Var h = x;
  for (size_t i = 0; i < layers_.size(); ++i) {
    h = (*layers_[i])(h);
    if (i + 1 < layers_.size()) h = Activate(act_, h);
  }
  return h;
}

FiLM::FiLM(int64_t cond_dim, int64_t channels, Rng& rng) : channels_(channels), proj_(cond_dim, 2 * channels, rng) {
  RegisterModule("cond_encoder", &cond_encoder_);
  cond_encoder_.Adopt("1", &proj_);  // index 1 of Sequential(Mish, Linear)
}

Var FiLM::Embed(const Var& cond) const {
  G2P_CHECK(cond.dim() == 2, ToString(cond.shape()));
  return proj_(Mish(cond));
}

Var FiLM::Modulate(const Var& x, const Var& embed) const {
  G2P_CHECK(x.dim() >= 2 && x.size(1) == channels_ && embed.dim() == 2 && embed.size(0) == x.size(0) &&
                embed.size(1) == 2 * channels_,
            ToString(x.shape()), ToString(embed.shape()), channels_);
  Shape bshape(x.dim(), 1);
  bshape[0] = x.size(0);
  bshape[1] = channels_;
  const Var scale = Reshape(Slice(embed, 1, 0, channels_), bshape);
  const Var shift = Reshape(Slice(embed, 1, channels_, 2 * channels_), bshape);
  return scale * x + shift;
}

}  // namespace g2p::nn
