// The affordance heads and their pre-training loss.
#include "learners/affordance/heads.h"

#include <cmath>

#include "core/geometry/rotation6d.h"
#include "core/util/check.h"

namespace g2p::affordance {
namespace {

constexpr Conv2dArgs kSame3x3{.pad_h = 1, .pad_w = 1};

// The rows whose mask is 1. Masked terms select these rows *before* computing anything: a
// masked-out row may hold targets no term is defined on (a zero 6-D rotation, whose
// Gram–Schmidt is NaN), and Σ mask·v would let 0·NaN = NaN through to the loss and gradients.
std::vector<int64_t> ValidRows(const Tensor& mask) {
  std::vector<int64_t> rows;
  for (int64_t i = 0; i < mask.numel(); ++i)
    if (mask.data()[i] > 0.5f) rows.push_back(i);
  return rows;
}

Var Rows(const Var& x, const std::vector<int64_t>& rows) {
  return IndexSelect(x, 0, rows);
}
Var Rows(const Tensor& x, const std::vector<int64_t>& rows) {
  return IndexSelect(Constant(x.Contiguous()), 0, rows);
}

// conv2(up(a)) with conv2 3×3 over the upsampled map, computed without convolving it: a
// per-pixel channel mixing commutes with a per-channel spatial linear map, so each tap's mixing
// (a 1×1 conv to 9·64 channels) runs on the 16×16 grid, the 9·64 maps are upsampled, and TapSum
// adds them shifted. Exact in real arithmetic, 4× fewer multiply-adds than the 3×3 conv at
// 32×32 and no 32×32 im2col columns (the heads' costliest part in training).
Var UpsampledConv3x3(const Var& a, const nn::Conv2d& conv) {
  const Var& w = conv.weight;  // [O, C, 3, 3]
  const int64_t o = w.size(0), c = w.size(1);
  const Var taps = Reshape(Permute(Reshape(w, {o, c, 9}), {2, 0, 1}), {9 * o, c, 1, 1});
  const Var y = TapSum(UpsampleBilinear2x(Conv2d(a, taps, Var(), Conv2dArgs{})), 3);
  return Add(y, Reshape(conv.bias, {1, o, 1, 1}));
}

}  // namespace

ContactHead::ContactHead(int64_t channels, Rng& rng)
    : conv1_(channels, 128, 3, rng, kSame3x3), conv2_(128, 64, 3, rng, kSame3x3), head_(64, 1, 1, rng) {
  RegisterModule("conv1", &conv1_);
  RegisterModule("conv2", &conv2_);
  RegisterModule("head", &head_);
}

Var ContactHead::operator()(const Var& f) const {
  // head(up(h)) = up(head(h)) for the same reason (and bilinear weights sum to 1, so the bias
  // commutes too): the 1×1 head runs at 32×32 and only its one channel is upsampled to 64×64.
  const Var h = Relu(UpsampledConv3x3(Relu(conv1_(f)), conv2_));
  const Var logits = UpsampleBilinear2x(head_(h));  // [N, 1, 4h, 4w]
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
  const Var zero = Constant(Tensor::Zeros({}));
  const std::vector<int64_t> contact = ValidRows(t.contact_valid), subgoal = ValidRows(t.subgoal_valid);
  l.heatmap = l.coord = l.position = l.rotation = zero;  // a term with no valid row is 0
  if (!contact.empty()) {
    const Var logits = Rows(out.heatmap, contact);  // [n_c, 64, 64]
    const int64_t nc = static_cast<int64_t>(contact.size());
    // Softmax cross-entropy over the cells against the normalised Gaussian.
    const Var logp = LogSoftmax(Reshape(logits, {nc, cells}), 1);
    l.heatmap = Mean(Neg(Sum(logp * Reshape(Rows(t.heatmap, contact), {nc, cells}), {1})));
    const Var duv = SpatialSoftArgmax(logits) - Rows(t.uv, contact);
    l.coord = Mean(Sum(duv * duv, {1}));
  }
  if (!subgoal.empty()) {
    const Var pred = Rows(out.subgoal, subgoal), target = Rows(t.subgoal, subgoal);  // [n_s, 9]
    const Var dpos = Slice(pred, 1, 0, 3) - Slice(target, 1, 0, 3);
    l.position = Mean(Sum(dpos * dpos, {1}));
    l.rotation = Mean(GeodesicDistance6d(Slice(pred, 1, 3, 9), Slice(target, 1, 3, 9)));
  }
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
