// The affordance heads (docs/design.md) on frozen backbone features [N, C, 16, 16]:
//   contact: conv1 (C→128, 3×3) → ReLU → ×2 → conv2 (128→64, 3×3) → ReLU → ×2 → head (64→1, 1×1)
//            = 64×64 logits;
//   subgoal: global average pool → fc1 (C→256) → ReLU → fc2 (256→256) → ReLU → fc3 (256→9).
// Parameter names match the checkpoint contract ("contact.conv1.weight", "subgoal.fc3.bias").
#pragma once

#include "core/nn/layers.h"

namespace g2p::affordance {

struct HeadsOutput {
  Var heatmap;  // [N, 64, 64] logits
  Var subgoal;  // [N, 9]: Δposition (3) + 6-D rotation (6), Eq. 2
};

class ContactHead final : public Module {
 public:
  ContactHead(int64_t channels, Rng& rng);
  Var operator()(const Var& features) const;  // [N, C, h, w] → [N, 4h, 4w]

 private:
  nn::Conv2d conv1_, conv2_, head_;
};

class SubgoalHead final : public Module {
 public:
  SubgoalHead(int64_t channels, Rng& rng);
  Var operator()(const Var& features) const;  // [N, C, h, w] → [N, 9]

 private:
  nn::Linear fc1_, fc2_, fc3_;
};

class AffordanceHeads final : public Module {
 public:
  AffordanceHeads(int64_t channels, Rng& rng);
  HeadsOutput operator()(const Var& features) const;

 private:
  ContactHead contact_;
  SubgoalHead subgoal_;
};

// Targets for a batch; invalid frames (mask 0) contribute nothing.
struct HeadsTargets {
  Tensor heatmap;        // [N, 64, 64] normalised Gaussian (sums to 1 where valid)
  Tensor uv;             // [N, 2] contact in [0, 1] (u along width, v along height)
  Tensor contact_valid;  // [N] 1/0
  Tensor subgoal;        // [N, 9]
  Tensor subgoal_valid;  // [N] 1/0
};

struct LossTerms {
  Var total;
  Var heatmap, coord, position, rotation;  // each a scalar mean over valid frames
};

// L = L_hm + L_coord + ‖d̂ − d‖² + d_geo(R̂, R) (the paper's Eq. for pre-training).
LossTerms AffordanceLoss(const HeadsOutput& out, const HeadsTargets& t);

// Gaussian heatmap target at uv ∈ [0,1]² on a size×size grid of cell centres, normalised.
Tensor GaussianTarget(double u, double v, int size, double sigma_cells);

}  // namespace g2p::affordance
