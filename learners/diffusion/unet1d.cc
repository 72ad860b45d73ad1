// The conditional 1-D UNet, in the original's construction order and names.
#include "learners/diffusion/unet1d.h"

#include <cmath>

#include "core/util/check.h"

namespace g2p::diffusion {

Conv1dBlock::Conv1dBlock(int64_t in, int64_t out, int kernel, int groups, Rng& rng)
    : conv_(in, out, kernel, rng, 1, kernel / 2), norm_(groups, out) {
  block_.Adopt("0", &conv_);
  block_.Adopt("1", &norm_);  // index 2 is the Mish
  RegisterModule("block", &block_);
}

ConditionalResidualBlock1D::ConditionalResidualBlock1D(int64_t in, int64_t out, int64_t cond_dim, int kernel,
                                                       int groups, Rng& rng)
    : first_(in, out, kernel, groups, rng), second_(out, out, kernel, groups, rng), film_(cond_dim, out, rng) {
  blocks_.Adopt("0", &first_);
  blocks_.Adopt("1", &second_);
  RegisterModule("blocks", &blocks_);
  RegisterModule("", &film_);  // FiLM names its layer "cond_encoder.1", as the block's own
  if (in != out) {
    residual_ = std::make_unique<nn::Conv1d>(in, out, 1, rng);
    RegisterModule("residual_conv", residual_.get());
  }
}

Var ConditionalResidualBlock1D::Forward(const Var& x, const Var& embed) const {
  const Var out = second_(film_.Modulate(first_(x), embed));
  return out + (residual_ ? (*residual_)(x) : x);
}

Tensor SinusoidalEmbedding(const std::vector<int64_t>& t, int64_t dim) {
  G2P_CHECK(dim >= 4 && dim % 2 == 0, dim);
  const int64_t half = dim / 2, n = static_cast<int64_t>(t.size());
  const double scale = std::log(10000.0) / static_cast<double>(half - 1);
  Tensor e = Tensor::Empty({n, dim});
  for (int64_t b = 0; b < n; ++b)
    for (int64_t i = 0; i < half; ++i) {
      // float32 as torch computes it: exp(arange·−scale) then t·freq
      const float freq = std::exp(static_cast<float>(i) * static_cast<float>(-scale));
      const float arg = static_cast<float>(t[b]) * freq;
      e.data()[b * dim + i] = std::sin(arg);
      e.data()[b * dim + half + i] = std::cos(arg);
    }
  return e;
}

ConditionalUnet1D::ConditionalUnet1D(const UnetShape& s, Rng& rng)
    : shape_(s),
      step_in_(s.step_embed_dim, 4 * s.step_embed_dim, rng),
      step_out_(4 * s.step_embed_dim, s.step_embed_dim, rng) {
  G2P_CHECK(!s.down_dims.empty(), "down_dims");
  step_encoder_.Adopt("1", &step_in_);  // Sequential(SinusoidalPosEmb, Linear, Mish, Linear)
  step_encoder_.Adopt("3", &step_out_);
  RegisterModule("diffusion_step_encoder", &step_encoder_);
  const int64_t cond = s.step_embed_dim + s.global_cond_dim, levels = static_cast<int64_t>(s.down_dims.size());
  std::vector<int64_t> dims = {s.input_dim};
  dims.insert(dims.end(), s.down_dims.begin(), s.down_dims.end());
  const auto block = [&](int64_t in, int64_t out) {
    return std::make_unique<ConditionalResidualBlock1D>(in, out, cond, s.kernel, s.groups, rng);
  };
  // The original builds mid_modules first, then the down and up paths.
  mid_[0] = block(dims.back(), dims.back());
  mid_[1] = block(dims.back(), dims.back());
  mid_container_.Adopt("0", mid_[0].get());
  mid_container_.Adopt("1", mid_[1].get());
  for (int64_t i = 0; i < levels; ++i) {
    Level l;
    l.first = block(dims[i], dims[i + 1]);
    l.second = block(dims[i + 1], dims[i + 1]);
    l.modules = std::make_unique<Container>();
    l.modules->Adopt("0", l.first.get());
    l.modules->Adopt("1", l.second.get());
    if (i < levels - 1) {
      l.down = std::make_unique<nn::Conv1d>(dims[i + 1], dims[i + 1], 3, rng, 2, 1);
      l.resample = std::make_unique<Container>();
      l.resample->Adopt("conv", l.down.get());
      l.modules->Adopt("2", l.resample.get());
    }
    down_container_.Adopt(std::to_string(i), l.modules.get());
    down_.push_back(std::move(l));
  }
  // Up over reversed(in_out[1:]): (dim_in, dim_out) = (dims[j], dims[j+1]) for j = levels−1 … 1.
  for (int64_t j = levels - 1, ind = 0; j >= 1; --j, ++ind) {
    Level l;
    l.first = block(2 * dims[j + 1], dims[j]);
    l.second = block(dims[j], dims[j]);
    l.modules = std::make_unique<Container>();
    l.modules->Adopt("0", l.first.get());
    l.modules->Adopt("1", l.second.get());
    if (ind < levels - 1) {  // always, as the original's is_last never holds on this path
      l.up = std::make_unique<nn::ConvTranspose1d>(dims[j], dims[j], 4, rng, 2, 1);
      l.resample = std::make_unique<Container>();
      l.resample->Adopt("conv", l.up.get());
      l.modules->Adopt("2", l.resample.get());
    }
    up_container_.Adopt(std::to_string(ind), l.modules.get());
    up_.push_back(std::move(l));
  }
  final_block_ = std::make_unique<Conv1dBlock>(s.down_dims[0], s.down_dims[0], s.kernel, 8, rng);
  final_conv_ = std::make_unique<nn::Conv1d>(s.down_dims[0], s.input_dim, 1, rng);
  final_container_.Adopt("0", final_block_.get());
  final_container_.Adopt("1", final_conv_.get());
  for (const Level& l : down_) blocks_.insert(blocks_.end(), {l.first.get(), l.second.get()});
  blocks_.insert(blocks_.end(), {mid_[0].get(), mid_[1].get()});
  for (const Level& l : up_) blocks_.insert(blocks_.end(), {l.first.get(), l.second.get()});
  // Registration order = the original's attribute order (its state dict's key order).
  RegisterModule("mid_modules", &mid_container_);
  RegisterModule("up_modules", &up_container_);
  RegisterModule("down_modules", &down_container_);
  RegisterModule("final_conv", &final_container_);
}

Var ConditionalUnet1D::Step(const std::vector<int64_t>& timesteps) const {
  const Var e = Constant(SinusoidalEmbedding(timesteps, shape_.step_embed_dim));
  return step_out_(Mish(step_in_(e)));
}

Var ConditionalUnet1D::operator()(const Var& sample, const std::vector<int64_t>& timesteps,
                                  const Var& global_cond) const {
  const int64_t b = sample.size(0);
  G2P_CHECK(sample.dim() == 3 && static_cast<int64_t>(timesteps.size()) == b, ToString(sample.shape()),
            timesteps.size());
  Var cond = Step(timesteps);
  if (shape_.global_cond_dim > 0) {
    G2P_CHECK(global_cond.defined() && global_cond.shape() == (Shape{b, shape_.global_cond_dim}),
              ToString(global_cond.shape()), shape_.global_cond_dim);
    cond = Concat(std::vector<Var>{cond, global_cond}, 1);
  }
  return Run(sample, [&](size_t i) { return blocks_[i]->film().Embed(cond); });
}

BoundConditioning ConditionalUnet1D::Bind(const Var& global_cond) const {
  const int64_t dt = shape_.step_embed_dim, dg = shape_.global_cond_dim;
  G2P_CHECK(dg == 0 || (global_cond.defined() && global_cond.dim() == 2 && global_cond.size(1) == dg),
            ToString(global_cond.shape()), dg);
  NoGradGuard no_grad;
  BoundConditioning bound;
  for (const ConditionalResidualBlock1D* block : blocks_) {
    const nn::Linear& proj = block->film().projection();
    bound.step_weights.push_back(proj.weight.value().Slice(1, 0, dt).Contiguous());
    Var constant = Reshape(proj.bias, {1, proj.bias.size(0)});
    if (dg > 0)
      constant =
          constant + Linear(Mish(global_cond), Constant(proj.weight.value().Slice(1, dt, dt + dg).Contiguous()), Var());
    bound.constant.push_back(constant);
  }
  return bound;
}

Var ConditionalUnet1D::operator()(const Var& sample, int64_t timestep, const BoundConditioning& bound) const {
  G2P_CHECK(sample.dim() == 3 && bound.constant.size() == blocks_.size(), ToString(sample.shape()));
  const int64_t rows = bound.constant.empty() ? 1 : bound.constant[0].size(0);
  G2P_CHECK(rows == sample.size(0), ToString(sample.shape()), "bound for", rows, "samples");
  const Var step = Mish(Step({timestep}));
  return Run(sample,
             [&](size_t i) { return Linear(step, Constant(bound.step_weights[i]), Var()) + bound.constant[i]; });
}

Var ConditionalUnet1D::Run(const Var& sample, const std::function<Var(size_t)>& embed_of) const {
  const int64_t horizon = sample.size(1);
  G2P_CHECK(sample.size(2) == shape_.input_dim, ToString(sample.shape()), shape_.input_dim);
  G2P_CHECK(horizon % (int64_t{1} << (down_.size() - 1)) == 0, "horizon", horizon, "levels", down_.size());
  size_t block = 0;
  const auto apply = [&](const ConditionalResidualBlock1D& b, const Var& x) {
    return b.Forward(x, embed_of(block++));
  };
  Var x = Transpose(sample, 1, 2);  // [B, C, T]
  std::vector<Var> skips;
  for (const Level& l : down_) {
    x = apply(*l.second, apply(*l.first, x));
    skips.push_back(x);
    if (l.down) x = (*l.down)(x);
  }
  for (const auto& m : mid_) x = apply(*m, x);
  for (const Level& l : up_) {
    x = Concat(std::vector<Var>{x, skips.back()}, 1);
    skips.pop_back();
    x = apply(*l.second, apply(*l.first, x));
    if (l.up) x = (*l.up)(x);
  }
  return Transpose((*final_conv_)((*final_block_)(x)), 1, 2);
}

}  // namespace g2p::diffusion
