// DDPM/DDIM arithmetic, in double precision per element as diffusers computes it in float32
// tensors (the difference is below the clip's resolution).
#include "learners/diffusion/noise_schedule.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::diffusion {

std::vector<double> SquaredCosCapV2Betas(int64_t train_steps) {
  const auto alpha_bar = [](double s) {
    const double c = std::cos((s + 0.008) / 1.008 * std::numbers::pi / 2);
    return c * c;
  };
  std::vector<double> betas(train_steps);
  const double n = static_cast<double>(train_steps);
  for (int64_t i = 0; i < train_steps; ++i) betas[i] = std::min(1.0 - alpha_bar((i + 1) / n) / alpha_bar(i / n), 0.999);
  return betas;
}

NoiseSchedule::NoiseSchedule(int64_t train_steps) : betas_(SquaredCosCapV2Betas(train_steps)) {
  G2P_CHECK(train_steps > 0, train_steps);
  double product = 1.0;
  for (double b : betas_) alphas_cumprod_.push_back(product *= 1.0 - b);
}

Tensor NoiseSchedule::AddNoise(const Tensor& x0, const Tensor& noise, const std::vector<int64_t>& t) const {
  G2P_CHECK(x0.shape() == noise.shape() && x0.size(0) == static_cast<int64_t>(t.size()), ToString(x0.shape()),
            ToString(noise.shape()), t.size());
  Tensor out = Tensor::Empty(x0.shape());
  const int64_t row = x0.numel() / x0.size(0);
  for (int64_t i = 0; i < x0.size(0); ++i) {
    const double a = std::sqrt(alphas_cumprod_[t[i]]), s = std::sqrt(1.0 - alphas_cumprod_[t[i]]);
    for (int64_t j = i * row; j < (i + 1) * row; ++j)
      out.data()[j] = static_cast<float>(a * x0.data()[j] + s * noise.data()[j]);
  }
  return out;
}

std::vector<int64_t> NoiseSchedule::DdimTimesteps(int64_t n) const {
  G2P_CHECK(n > 0 && n <= train_steps(), n, train_steps());
  const int64_t ratio = train_steps() / n;
  std::vector<int64_t> t(n);
  for (int64_t i = 0; i < n; ++i) t[i] = (n - 1 - i) * ratio;
  return t;
}

namespace {
// x̂₀ = (x − √(1 − ᾱ)·ε)/√ᾱ, clipped to [−1, 1].
double PredictedSample(double x, double eps, double alpha_prod) {
  return std::clamp((x - std::sqrt(1.0 - alpha_prod) * eps) / std::sqrt(alpha_prod), -1.0, 1.0);
}
}  // namespace

Tensor NoiseSchedule::DdimStep(const Tensor& epsilon, int64_t t, int64_t stride, const Tensor& x) const {
  const double a = alphas_cumprod_[t], a_prev = AlphaCumprodOrOne(t - stride);
  Tensor out = Tensor::Empty(x.shape());
  for (int64_t j = 0; j < x.numel(); ++j) {
    const double eps = epsilon.data()[j], x0 = PredictedSample(x.data()[j], eps, a);
    // diffusers keeps the model's ε for the direction (use_clipped_model_output = False).
    out.data()[j] = static_cast<float>(std::sqrt(a_prev) * x0 + std::sqrt(1.0 - a_prev) * eps);
  }
  return out;
}

void FillNormalRows(Tensor& x, const std::vector<Rng*>& rows) {
  G2P_CHECK(x.size(0) == static_cast<int64_t>(rows.size()), ToString(x.shape()), rows.size());
  for (size_t b = 0; b < rows.size(); ++b) {
    Tensor row = x.Slice(0, static_cast<int64_t>(b), static_cast<int64_t>(b) + 1);  // a view of x
    rows[b]->FillNormal(row, 0.0, 1.0);
  }
}

Tensor NoiseSchedule::DdpmStep(const Tensor& epsilon, int64_t t, const Tensor& x, const std::vector<Rng*>& rows) const {
  Tensor noise = Tensor::Zeros(x.shape());
  if (t > 0) FillNormalRows(noise, rows);
  return DdpmStepWithNoise(epsilon, t, x, noise);
}

Tensor NoiseSchedule::DdpmStepWithNoise(const Tensor& epsilon, int64_t t, const Tensor& x, const Tensor& noise) const {
  const double a = alphas_cumprod_[t], a_prev = AlphaCumprodOrOne(t - 1);
  const double alpha_t = a / a_prev, beta_t = 1.0 - alpha_t;
  const double coef_x0 = std::sqrt(a_prev) * beta_t / (1.0 - a),
               coef_xt = std::sqrt(alpha_t) * (1.0 - a_prev) / (1.0 - a);
  const double sigma = t > 0 ? std::sqrt(std::max((1.0 - a_prev) / (1.0 - a) * beta_t, 1e-20)) : 0.0;
  Tensor out = Tensor::Empty(x.shape());
  for (int64_t j = 0; j < x.numel(); ++j) {
    const double x0 = PredictedSample(x.data()[j], epsilon.data()[j], a);
    out.data()[j] = static_cast<float>(coef_x0 * x0 + coef_xt * x.data()[j] + sigma * noise.data()[j]);
  }
  return out;
}

}  // namespace g2p::diffusion
