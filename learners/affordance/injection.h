// The affordance prior injected into a policy (the paper's "downstream injection"): the heads run
// on the policy camera's backbone features at every step, the differentiable top-K readout gives
// (u_i, v_i, s_i) per peak and the sub-goal head δ (9-D). Two shapes of the same readout:
//   Tokens()        for transformer learners (ACT, the VLA):
//                   a_i = [u_i, v_i, s_i, 0₉] (K of them) and a_sg = [0₃, δ], width 12;
//   Conditioning()  for Diffusion Policy's FiLM vector: [u₁, v₁, s₁, …, u_K, v_K, s_K, δ].
// The behaviour-cloning loss reaches the heads through the readout, so they fine-tune jointly.
#pragma once

#include <string>

#include "core/util/config.h"
#include "learners/affordance/heads.h"

namespace g2p::affordance {

inline constexpr int64_t kTokenWidth = 12;
// The readout's defaults: K peaks, ±2-cell windows, 4-cell suppression (cells of the 64 grid).
inline constexpr int kReadoutPeaks = 3, kReadoutWindow = 2, kReadoutNms = 4;

struct InjectionConfig {
  int k = kReadoutPeaks;                           // readout peaks
  bool contact = true;                             // the K contact tokens (the "w/o contact point" ablation sets false)
  bool subgoal = true;                             // the sub-goal token (the "w/o sub-goal" ablation sets false)
  int window = kReadoutWindow, nms = kReadoutNms;  // readout window and suppression radius, in cells of 64
  void Register(ConfigSchema& s, const std::string& prefix);
  int64_t tokens() const { return (contact ? k : 0) + (subgoal ? 1 : 0); }
  int64_t conditioning_dim() const { return (contact ? 3 * k : 0) + (subgoal ? 9 : 0); }
};

class AffordanceInjection final : public Module {
 public:
  AffordanceInjection(int64_t channels, const InjectionConfig& config, Rng& rng);
  // features [B, C, 16, 16] → tokens [B, config.tokens(), 12]; the readout they were made from
  // is returned through peaks [B, K, 3] and subgoal [B, 9] when asked (for drawing; left undefined
  // for a part the config switches off).
  Var Tokens(const Var& features, Var* peaks = nullptr, Var* subgoal = nullptr) const;
  // features [B, C, 16, 16] → [B, config.conditioning_dim()]; the readout through peaks and
  // subgoal as Tokens gives it.
  Var Conditioning(const Var& features, Var* peaks = nullptr, Var* subgoal = nullptr) const;
  // The readout itself, for drawing: peaks [B, K, 3] (u, v, s) and δ [B, 9].
  void Readout(const Var& features, Var* peaks, Var* subgoal) const;
  AffordanceHeads& heads() { return heads_; }
  const AffordanceHeads& heads() const { return heads_; }
  const InjectionConfig& config() const { return config_; }

 private:
  InjectionConfig config_;
  AffordanceHeads heads_;
};

}  // namespace g2p::affordance
