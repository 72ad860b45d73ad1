// The readout as tokens or as a conditioning vector.
#include "learners/affordance/injection.h"

#include "core/autodiff/ops.h"

namespace g2p::affordance {

void InjectionConfig::Register(ConfigSchema& s, const std::string& prefix) {
  s.Add(prefix + "k", &k, "contact peaks read out of the heatmap (top-K)");
  s.Add(prefix + "contact", &contact, "inject the K contact tokens");
  s.Add(prefix + "subgoal", &subgoal, "inject the sub-goal token");
  s.Add(prefix + "window", &window, "readout soft-argmax window half-width, cells of 64");
  s.Add(prefix + "nms", &nms, "readout non-maximum suppression radius, cells of 64");
}

AffordanceInjection::AffordanceInjection(int64_t channels, const InjectionConfig& config, Rng& rng)
    : config_(config), heads_(channels, rng) {
  RegisterModule("heads", &heads_);
}

void AffordanceInjection::Readout(const Var& features, Var* peaks, Var* subgoal) const {
  const HeadsOutput out = heads_(features);
  if (peaks) *peaks = TopKReadout(out.heatmap, config_.k, config_.window, config_.nms);  // [B, K, 3]
  if (subgoal) *subgoal = out.subgoal;                                                   // [B, 9]
}

Var AffordanceInjection::Tokens(const Var& features, Var* peaks_out, Var* subgoal_out) const {
  const int64_t b = features.size(0), k = config_.k;
  Var peaks, delta;
  Readout(features, config_.contact ? &peaks : nullptr, config_.subgoal ? &delta : nullptr);
  if (peaks_out) *peaks_out = peaks;  // what was injected, nothing more (undefined when switched off)
  if (subgoal_out) *subgoal_out = delta;
  std::vector<Var> tokens;
  if (config_.contact)  // a_i = [u_i, v_i, s_i, 0₉]
    tokens.push_back(Concat(std::vector<Var>{peaks, Constant(Tensor::Zeros({b, k, kTokenWidth - 3}))}, 2));
  if (config_.subgoal)  // a_sg = [0₃, δ]
    tokens.push_back(Reshape(Concat(std::vector<Var>{Constant(Tensor::Zeros({b, 3})), delta}, 1), {b, 1, kTokenWidth}));
  return tokens.size() == 1 ? tokens[0] : Concat(tokens, 1);
}

Var AffordanceInjection::Conditioning(const Var& features, Var* peaks_out, Var* subgoal_out) const {
  const int64_t b = features.size(0);
  Var peaks, delta;
  Readout(features, config_.contact ? &peaks : nullptr, config_.subgoal ? &delta : nullptr);
  if (peaks_out) *peaks_out = peaks;
  if (subgoal_out) *subgoal_out = delta;
  std::vector<Var> parts;
  if (config_.contact) parts.push_back(Reshape(peaks, {b, 3 * config_.k}));
  if (config_.subgoal) parts.push_back(delta);
  return parts.size() == 1 ? parts[0] : Concat(parts, 1);
}

}  // namespace g2p::affordance
