// The affordance heads and their pre-training loss.
#include "learners/affordance/heads.h"

#include <cmath>

#include "core/geometry/rotation6d.h"
#include "core/util/check.h"

namespace g2p::affordance {
namespace {

constexpr Conv2dArgs kSame3x3{.pad_h = 1, .pad_w = 1};

// Σ_i mask_i · v_i / max(1, Σ mask): the mean over valid frames, 0 when none are valid.
Var MaskedMean(const Var& per_frame, const Tensor& mask) {
  double count = 0;
  for (int64_t i = 0; i < mask.numel(); ++i) count += mask.data()[i];
  return Scale(Sum(per_frame * Constant(mask)), 1.0 / std::max(1.0, count));
}

}  // namespace

ContactHead::ContactHead(int64_t channels, Rng& rng)
    : conv1_(channels, 128, 3, rng, kSame3x3), conv2_(128, 64, 3, rng, kSame3x3), head_(64, 1, 1, rng) {
  RegisterModule("conv1", &conv1_);
  RegisterModule("conv2", &conv2_);
  RegisterModule("head", &head_);
}

Var ContactHead::operator()(const Var& f) const {
  const Var h = UpsampleBilinear2x(Relu(conv2_(UpsampleBilinear2x(Relu(conv1_(f))))));
  const Var logits = head_(h);  // [N, 1, 4h, 4w]
  return Reshape(logits, {logits.size(0), logits.size(2), logits.size(3)});
}

SubgoalHead::SubgoalHead(int64_t channels, Rng& rng)
    : fc1_(channels, 256, rng), fc2_(256, 256, rng), fc3_(256, 9, rng) {
  RegisterModule("fc1", &fc1_);
  RegisterModule("fc2", &fc2_);
  RegisterModule("fc3", &fc3_);
}

Var SubgoalHead::operator()(const Var& f) const {
  return fc3_(Relu(fc2_(Relu(fc1_(GlobalAvgPool(f))))));
}

AffordanceHeads::AffordanceHeads(int64_t channels, Rng& rng) : contact_(channels, rng), subgoal_(channels, rng) {
  RegisterModule("contact", &contact_);
  RegisterModule("subgoal", &subgoal_);
}

HeadsOutput AffordanceHeads::operator()(const Var& features) const {
  return {contact_(features), subgoal_(features)};
}

LossTerms AffordanceLoss(const HeadsOutput& out, const HeadsTargets& t) {
  const int64_t n = out.heatmap.size(0), cells = out.heatmap.size(1) * out.heatmap.size(2);
  G2P_CHECK(
      t.heatmap.shape() == out.heatmap.shape() && t.uv.shape() == Shape({n, 2}) && t.subgoal.shape() == Shape({n, 9}),
      ToString(t.heatmap.shape()), ToString(out.heatmap.shape()), ToString(t.uv.shape()), ToString(t.subgoal.shape()));
  LossTerms l;
  // Softmax cross-entropy over the cells against the normalised Gaussian.
  const Var logp = LogSoftmax(Reshape(out.heatmap, {n, cells}), 1);
  l.heatmap = MaskedMean(Neg(Sum(logp * Constant(t.heatmap.Reshape({n, cells})), {1})), t.contact_valid);
  const Var duv = SpatialSoftArgmax(out.heatmap) - Constant(t.uv);
  l.coord = MaskedMean(Sum(duv * duv, {1}), t.contact_valid);
  const Var dpos = Slice(out.subgoal, 1, 0, 3) - Constant(t.subgoal.Slice(1, 0, 3).Contiguous());
  l.position = MaskedMean(Sum(dpos * dpos, {1}), t.subgoal_valid);
  l.rotation =
      MaskedMean(GeodesicDistance6d(Slice(out.subgoal, 1, 3, 9), Constant(t.subgoal.Slice(1, 3, 9).Contiguous())),
                 t.subgoal_valid);
  l.total = l.heatmap + l.coord + l.position + l.rotation;
  return l;
}

Tensor GaussianTarget(double u, double v, int size, double sigma_cells) {
  Tensor t = Tensor::Empty({size, size});
  double sum = 0;
  for (int r = 0; r < size; ++r)
    for (int c = 0; c < size; ++c) {
      const double dx = (c + 0.5) - u * size, dy = (r + 0.5) - v * size;
      sum += t.data()[r * size + c] =
          static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2 * sigma_cells * sigma_cells)));
    }
  for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = static_cast<float>(t.data()[i] / sum);
  return t;
}

}  // namespace g2p::affordance
