// Optimisers, gradient clipping, learning-rate schedules and the weight EMA.
#include "core/optim/optimizer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p {

Optimizer::Optimizer(std::vector<ParamGroup> groups) : groups_(std::move(groups)) {
  for (const auto& g : groups_) G2P_CHECK(g.lr >= 0.0 && g.weight_decay >= 0.0, g.name, g.lr, g.weight_decay);
}

void Optimizer::ZeroGrad() {
  for (auto& g : groups_)
    for (auto& p : g.params) p.ZeroGrad();
}

Sgd::Sgd(std::vector<ParamGroup> groups, double momentum) : Optimizer(std::move(groups)), momentum_(momentum) {
  G2P_CHECK(momentum >= 0.0, momentum);
  buffers_.resize(groups_.size());
  for (size_t i = 0; i < groups_.size(); ++i) buffers_[i].resize(groups_[i].params.size());
}

void Sgd::Step() {
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    const float lr = static_cast<float>(this->lr(static_cast<int>(gi)));
    const float wd = static_cast<float>(groups_[gi].weight_decay), mu = static_cast<float>(momentum_);
    for (size_t pi = 0; pi < groups_[gi].params.size(); ++pi) {
      Var& p = groups_[gi].params[pi];
      if (!p.grad().defined()) continue;
      float* w = p.mutable_value().data();
      const float* g = p.grad().data();
      const int64_t n = p.value().numel();
      Tensor& buf = buffers_[gi][pi];
      const bool first = !buf.defined();
      if (mu != 0.0f && first) buf = Tensor::Empty(p.shape());
      for (int64_t i = 0; i < n; ++i) {
        float d = g[i] + wd * w[i];
        if (mu != 0.0f) {  // buf ← μ·buf + d (torch initialises buf to d on the first step)
          float& b = buf.data()[i];
          b = first ? d : mu * b + d;
          d = b;
        }
        w[i] -= lr * d;
      }
    }
  }
}

std::map<std::string, Tensor> Sgd::StateTensors() const {
  std::map<std::string, Tensor> out;
  for (size_t gi = 0; gi < buffers_.size(); ++gi)
    for (size_t pi = 0; pi < buffers_[gi].size(); ++pi)
      if (buffers_[gi][pi].defined())
        out["sgd." + std::to_string(gi) + "." + std::to_string(pi) + ".momentum"] = buffers_[gi][pi];
  return out;
}

void Sgd::LoadStateTensors(const std::map<std::string, Tensor>& tensors, const std::string& source) {
  for (size_t gi = 0; gi < buffers_.size(); ++gi)
    for (size_t pi = 0; pi < buffers_[gi].size(); ++pi) {
      const std::string name = "sgd." + std::to_string(gi) + "." + std::to_string(pi) + ".momentum";
      const auto it = tensors.find(name);
      if (it == tensors.end()) continue;  // no step taken yet for this parameter
      const Shape& want = groups_[gi].params[pi].shape();
      if (it->second.shape() != want)
        G2P_FAIL(source, ": optimiser state '", name, "' has shape ", ToString(it->second.shape()), ", its parameter ",
                 ToString(want));
      buffers_[gi][pi] = it->second.Contiguous().Clone();
    }
}

Adam::Adam(std::vector<ParamGroup> groups, AdamOptions options) : Optimizer(std::move(groups)), o_(options) {
  state_.resize(groups_.size());
  for (size_t i = 0; i < groups_.size(); ++i) state_[i].resize(groups_[i].params.size());
}

std::map<std::string, Tensor> Adam::StateTensors() const {
  std::map<std::string, Tensor> out;
  for (size_t gi = 0; gi < state_.size(); ++gi)
    for (size_t pi = 0; pi < state_[gi].size(); ++pi) {
      const State& st = state_[gi][pi];
      if (!st.m.defined()) continue;
      const std::string base = "adam." + std::to_string(gi) + "." + std::to_string(pi) + ".";
      out[base + "m"] = st.m;
      out[base + "v"] = st.v;
      out[base + "step"] = Tensor::Full({1}, static_cast<float>(st.step));  // exact below 2^24 steps
    }
  return out;
}

void Adam::LoadStateTensors(const std::map<std::string, Tensor>& tensors, const std::string& source) {
  for (size_t gi = 0; gi < state_.size(); ++gi)
    for (size_t pi = 0; pi < state_[gi].size(); ++pi) {
      const std::string base = "adam." + std::to_string(gi) + "." + std::to_string(pi) + ".";
      const auto m = tensors.find(base + "m"), v = tensors.find(base + "v"), step = tensors.find(base + "step");
      if (m == tensors.end() || v == tensors.end() || step == tensors.end()) continue;
      const Shape& want = groups_[gi].params[pi].shape();
      if (m->second.shape() != want || v->second.shape() != want)
        G2P_FAIL(source, ": optimiser state '", base, "m' has shape ", ToString(m->second.shape()), ", its parameter ",
                 ToString(want));
      state_[gi][pi] = {m->second.Contiguous().Clone(), v->second.Contiguous().Clone(),
                        static_cast<int64_t>(step->second.data()[0])};
    }
}

void Adam::Step() {
  for (size_t gi = 0; gi < groups_.size(); ++gi) {
    const double lr = this->lr(static_cast<int>(gi)), wd = groups_[gi].weight_decay;
    for (size_t pi = 0; pi < groups_[gi].params.size(); ++pi) {
      Var& p = groups_[gi].params[pi];
      if (!p.grad().defined()) continue;
      State& s = state_[gi][pi];
      if (!s.m.defined()) {
        s.m = Tensor::Zeros(p.shape());
        s.v = Tensor::Zeros(p.shape());
      }
      ++s.step;
      const float b1 = static_cast<float>(o_.beta1), b2 = static_cast<float>(o_.beta2);
      const double bc1 = 1.0 - std::pow(o_.beta1, static_cast<double>(s.step));
      const double bc2 = 1.0 - std::pow(o_.beta2, static_cast<double>(s.step));
      // torch: p ← p − (lr/bc1) · m / (√v / √bc2 + eps)
      const float step_size = static_cast<float>(lr / bc1), inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bc2));
      const float eps = static_cast<float>(o_.eps), decay = static_cast<float>(1.0 - lr * wd);
      const float l2 = o_.decoupled_weight_decay ? 0.0f : static_cast<float>(wd);
      const bool decoupled = o_.decoupled_weight_decay && wd != 0.0;
      float* w = p.mutable_value().data();
      const float* g = p.grad().data();
      float *m = s.m.data(), *v = s.v.data();
      // Captured by value: through references the stores to w, m, v could alias the captures, so
      // GCC reloaded them every element and kept the loop scalar.
      ParallelFor(p.value().numel(), 1 << 16, [=](int64_t lo, int64_t hi) {
        const float keep = decoupled ? decay : 1.0f;
        for (int64_t i = lo; i < hi; ++i) {
          const float wi = w[i] * keep;
          const float gi2 = g[i] + l2 * wi;
          const float mi = b1 * m[i] + (1.0f - b1) * gi2;
          const float vi = b2 * v[i] + (1.0f - b2) * gi2 * gi2;
          m[i] = mi;
          v[i] = vi;
          w[i] = wi - step_size * mi / (std::sqrt(vi) * inv_sqrt_bc2 + eps);
        }
      });
    }
  }
}

void CheckFiniteStep(const std::string& what, int64_t step, const std::vector<std::pair<std::string, Var>>& terms,
                     double grad_norm, const std::string& hint) {
  for (const auto& [name, v] : terms)
    if (!std::isfinite(v.value().data()[0]))
      G2P_FAIL(what, " step ", step + 1, ": loss term '", name, "' is ", v.value().data()[0], " (", hint, ")");
  if (!std::isfinite(grad_norm))
    G2P_FAIL(what, " step ", step + 1, ": the gradient norm is ", grad_norm, " (non-finite gradient)");
}

namespace {

// Σ g² of one span in double (a float's square is exact in a double): sixteen lanes, lane l
// summing elements l, l + 16, …, then the lanes in order. The order depends on the span alone, so
// the compiler may keep the lanes in vector registers; a single running sum was one dependent add
// per element, 3 % of a Diffusion Policy step.
double SumOfSquares(const float* g, int64_t n) {
  constexpr int64_t kLanes = 16;
  double lane[kLanes] = {};
  int64_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int64_t l = 0; l < kLanes; ++l) lane[l] += static_cast<double>(g[i + l]) * g[i + l];
  for (int64_t l = 0; i + l < n; ++l) lane[l] += static_cast<double>(g[i + l]) * g[i + l];
  double sum = 0.0;
  for (double x : lane) sum += x;
  return sum;
}

struct GradSpan {
  float* g;
  int64_t n;
};

// Every gradient cut into spans of a fixed size: the partial sums, added in span order, give the
// same norm for every thread count.
std::vector<GradSpan> GradSpans(std::vector<Var>& params) {
  constexpr int64_t kSpan = int64_t{1} << 15;
  std::vector<GradSpan> spans;
  for (auto& p : params) {
    if (!p.grad().defined()) continue;
    float* g = p.mutable_grad().data();
    const int64_t n = p.grad().numel();
    for (int64_t lo = 0; lo < n; lo += kSpan) spans.push_back({g + lo, std::min(kSpan, n - lo)});
  }
  return spans;
}

}  // namespace

double ClipGradNorm(std::vector<Var> params, double max_norm) {
  const std::vector<GradSpan> spans = GradSpans(params);
  std::vector<double> partial(spans.size());
  const int64_t count = static_cast<int64_t>(spans.size());
  ParallelFor(count, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) partial[i] = SumOfSquares(spans[i].g, spans[i].n);
  });
  double sq = 0.0;
  for (double x : partial) sq += x;
  const double norm = std::sqrt(sq);
  const double factor = max_norm / (norm + 1e-6);
  if (factor < 1.0)
    ParallelFor(count, 1, [&](int64_t lo, int64_t hi) {  // element-wise: any split, the same bits
      for (int64_t i = lo; i < hi; ++i)
        for (int64_t j = 0; j < spans[i].n; ++j) spans[i].g[j] = static_cast<float>(spans[i].g[j] * factor);
    });
  return norm;
}

double Schedule::Factor(int64_t step) const {
  if (kind == Kind::kConstant) return 1.0;
  if (step < warmup_steps) return static_cast<double>(step) / static_cast<double>(std::max<int64_t>(1, warmup_steps));
  const double progress =
      static_cast<double>(step - warmup_steps) / static_cast<double>(std::max<int64_t>(1, total_steps - warmup_steps));
  return std::max(0.0, 0.5 * (1.0 + std::cos(std::numbers::pi * progress)));
}

Ema::Ema(const std::vector<Var>& params, Options options) : o_(options) {
  for (const auto& p : params) shadow_.push_back(p.value().Clone());
}

Ema::Ema(const std::vector<Var>& params, std::vector<Tensor> averaged, Options options)
    : o_(options), shadow_(std::move(averaged)) {
  G2P_CHECK(params.size() == shadow_.size(), params.size(), shadow_.size());
  for (size_t i = 0; i < params.size(); ++i) {
    G2P_CHECK(params[i].shape() == shadow_[i].shape(), i, ToString(params[i].shape()), ToString(shadow_[i].shape()));
    std::copy_n(params[i].value().data(), shadow_[i].numel(), shadow_[i].data());
  }
}

double Ema::Decay(int64_t optimization_step) const {
  const int64_t s = std::max<int64_t>(0, optimization_step - o_.update_after_step - 1);
  if (s <= 0) return 0.0;
  const double value = 1.0 - std::pow(1.0 + static_cast<double>(s) / o_.inv_gamma, -o_.power);
  return std::max(o_.min_value, std::min(value, o_.max_value));
}

void Ema::Update(const std::vector<Var>& params) {
  G2P_CHECK(params.size() == shadow_.size(), params.size(), shadow_.size());
  last_decay_ = Decay(step_);
  const float d = static_cast<float>(last_decay_);
  for (size_t i = 0; i < params.size(); ++i) {
    float* e = shadow_[i].data();
    const float* p = params[i].value().data();
    // ema + (1 − d)·(p − ema): the original's d·ema + (1 − d)·p, with an unchanged (frozen)
    // parameter's average left exactly as it is rather than drifting by rounding.
    const int64_t n = shadow_[i].numel();  // hoisted: the writes to e could alias the shape
    ParallelFor(n, 1 << 15, [&](int64_t lo, int64_t hi) {  // element-wise: any split, the same bits
      for (int64_t j = lo; j < hi; ++j) e[j] += (1.0f - d) * (p[j] - e[j]);
    });
  }
  ++step_;
}

}  // namespace g2p
