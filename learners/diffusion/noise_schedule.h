// The noise schedule and samplers of diffusers' DDPMScheduler and DDIMScheduler as Diffusion
// Policy configures them: `squaredcos_cap_v2` betas (Nichol & Dhariwal's cosine ᾱ, each β capped
// at 0.999), ε-prediction, the predicted x₀ clipped to [−1, 1] (actions are min–max normalised
// to that range), DDPM's "fixed_small" variance, DDIM with η = 0, `set_alpha_to_one` and
// "leading" timestep spacing.
#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/tensor.h"

namespace g2p {
class Rng;
}

namespace g2p::diffusion {

class NoiseSchedule {
 public:
  explicit NoiseSchedule(int64_t train_steps = 100);
  int64_t train_steps() const { return static_cast<int64_t>(betas_.size()); }
  double beta(int64_t t) const { return betas_[t]; }
  double alpha_cumprod(int64_t t) const { return alphas_cumprod_[t]; }

  // x_t = √ᾱ_t·x₀ + √(1 − ᾱ_t)·ε, row i of x0 [B, …] at timestep t[i].
  Tensor AddNoise(const Tensor& x0, const Tensor& noise, const std::vector<int64_t>& t) const;

  // DDIM's timesteps for n inference steps: (0, r, 2r, …, (n−1)·r) reversed, r = T / n.
  std::vector<int64_t> DdimTimesteps(int64_t n) const;
  // One DDIM step (η = 0) from x_t to x_{t−r} given the predicted ε.
  Tensor DdimStep(const Tensor& epsilon, int64_t t, int64_t stride, const Tensor& x) const;
  // One DDPM step from x_t [B, …] to x_{t−1}, drawing the fixed_small noise when t > 0, row b's from
  // rows[b] (several rollouts sampled in one batch, each as it would be alone).
  Tensor DdpmStep(const Tensor& epsilon, int64_t t, const Tensor& x, const std::vector<Rng*>& rows) const;

 private:
  double AlphaCumprodOrOne(int64_t t) const { return t >= 0 ? alphas_cumprod_[t] : 1.0; }
  Tensor DdpmStepWithNoise(const Tensor& epsilon, int64_t t, const Tensor& x, const Tensor& noise) const;
  std::vector<double> betas_, alphas_cumprod_;
};

// Standard normal noise into x [B, …], row b drawn from rows[b]: each row what its stream alone
// would draw, whatever the batch.
void FillNormalRows(Tensor& x, const std::vector<Rng*>& rows);

// diffusers' betas_for_alpha_bar with the cosine transform: ᾱ(s) = cos²((s + 0.008)/1.008·π/2),
// β_i = min(1 − ᾱ((i+1)/T)/ᾱ(i/T), 0.999).
std::vector<double> SquaredCosCapV2Betas(int64_t train_steps);

}  // namespace g2p::diffusion
