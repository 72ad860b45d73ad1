// Module: named parameter trees and state loading.
#include "core/nn/module.h"

#include <cmath>

#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p {

Var& Module::RegisterParameter(const std::string& name, Tensor init) {
  params_.emplace_back(name, Var(std::move(init), true));
  return params_.back().second;
}

Tensor Module::RegisterBuffer(const std::string& name, Tensor init) {
  buffers_.emplace_back(name, std::move(init));
  return buffers_.back().second;
}

void Module::RegisterModule(const std::string& name, Module* child) {
  children_.emplace_back(name, child);
}

void Module::Collect(const std::string& prefix, std::vector<std::pair<std::string, Var>>& out) const {
  for (const auto& [name, p] : params_) out.emplace_back(prefix + name, p);
  for (const auto& [name, child] : children_) child->Collect(prefix + (name.empty() ? "" : name + "."), out);
}

void Module::CollectBuffers(const std::string& prefix, std::vector<std::pair<std::string, Tensor>>& out) const {
  for (const auto& [name, b] : buffers_) out.emplace_back(prefix + name, b);
  for (const auto& [name, child] : children_) child->CollectBuffers(prefix + (name.empty() ? "" : name + "."), out);
}

std::vector<std::pair<std::string, Tensor>> Module::NamedBuffers() const {
  std::vector<std::pair<std::string, Tensor>> out;
  CollectBuffers("", out);
  return out;
}

std::vector<std::pair<std::string, Var>> Module::NamedParameters() const {
  std::vector<std::pair<std::string, Var>> out;
  Collect("", out);
  return out;
}

std::vector<Var> Module::Parameters() const {
  std::vector<Var> out;
  for (auto& [name, p] : NamedParameters()) out.push_back(p);
  return out;
}

int64_t Module::NumParameters() const {
  int64_t n = 0;
  for (const auto& p : Parameters()) n += p.value().numel();
  return n;
}

void Module::Train(bool on) {
  training_ = on;
  for (auto& [name, child] : children_) child->Train(on);
}

void Module::ZeroGrad() {
  for (auto& p : Parameters()) p.ZeroGrad();
}

namespace {

const Tensor& StateTensor(const std::map<std::string, Tensor>& state, const std::string& name, const Shape& shape,
                          const std::string& source) {
  const auto it = state.find(name);
  if (it == state.end()) G2P_FAIL(source, ": missing tensor '", name, "' (shape ", ToString(shape), ")");
  if (it->second.shape() != shape)
    G2P_FAIL(source, ": tensor '", name, "' has shape ", ToString(it->second.shape()), ", expected ", ToString(shape));
  return it->second;
}

// A checkpoint of NaNs (a diverged run saved before the checks existed, a damaged file that still
// parses) would act as a flat, confident policy: refuse it, naming the tensor. Buffers may hold
// ±∞ (attention masks), never NaN.
const Tensor& Finite(const Tensor& t, const std::string& name, const std::string& source, bool allow_inf) {
  const Tensor c = t.Contiguous();
  const float* d = c.data();
  for (int64_t i = 0; i < c.numel(); ++i)
    if (std::isnan(d[i]) || (!allow_inf && std::isinf(d[i])))
      G2P_FAIL(source, ": tensor '", name, "' holds ", d[i], " at element ", i, " (expected finite weights)");
  return t;
}

}  // namespace

void Module::LoadState(const std::map<std::string, Tensor>& state, const std::string& source) {
  for (auto& [name, p] : NamedParameters())
    p.mutable_value().CopyFrom(Finite(StateTensor(state, name, p.shape(), source), name, source, false));
  // Buffers are handles onto the modules' own storage: copy into them in place.
  for (auto& [name, b] : NamedBuffers())
    b.CopyFrom(Finite(StateTensor(state, name, b.shape(), source), name, source, true));
}

std::map<std::string, Tensor> Module::State() const {
  std::map<std::string, Tensor> out;
  for (const auto& [name, p] : NamedParameters()) out[name] = p.value();
  for (const auto& [name, b] : NamedBuffers()) out[name] = b;
  return out;
}

Tensor KaimingUniformDefault(const Shape& shape, int64_t fan_in, Rng& rng) {
  const double bound = fan_in > 0 ? 1.0 / std::sqrt(static_cast<double>(fan_in)) : 0.0;
  Tensor t = Tensor::Empty(shape);
  rng.FillUniform(t, -bound, bound);
  return t;
}

Tensor XavierUniform(const Shape& shape, int64_t fan_in, int64_t fan_out, Rng& rng) {
  const double bound = std::sqrt(6.0 / static_cast<double>(fan_in + fan_out));
  Tensor t = Tensor::Empty(shape);
  rng.FillUniform(t, -bound, bound);
  return t;
}

}  // namespace g2p
