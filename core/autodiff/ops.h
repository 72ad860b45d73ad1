// Differentiable ops on VarT<T> (T = float, or double for gradient checks). Each op's forward
// and backward live together in one of the ops_*.cc files named in its section.
//
// Shapes are given in comments as [..]; "axis" may be negative (counted from the end).
#pragma once

#include <cstdint>
#include <vector>

#include "core/autodiff/var.h"

namespace g2p {

class Rng;

// --- ops_elementwise.cc: broadcasting arithmetic and pointwise functions -----------------
template <typename T>
VarT<T> Add(const VarT<T>& a, const VarT<T>& b);
template <typename T>
VarT<T> Sub(const VarT<T>& a, const VarT<T>& b);
template <typename T>
VarT<T> Mul(const VarT<T>& a, const VarT<T>& b);
template <typename T>
VarT<T> Div(const VarT<T>& a, const VarT<T>& b);
template <typename T>
VarT<T> Neg(const VarT<T>& x);
template <typename T>
VarT<T> Scale(const VarT<T>& x, double s);  // s·x
template <typename T>
VarT<T> AddScalar(const VarT<T>& x, double s);  // x + s
template <typename T>
VarT<T> Exp(const VarT<T>& x);
template <typename T>
VarT<T> Log(const VarT<T>& x);
template <typename T>
VarT<T> Sqrt(const VarT<T>& x);
template <typename T>
VarT<T> Pow(const VarT<T>& x, double p);
template <typename T>
VarT<T> Abs(const VarT<T>& x);
template <typename T>
VarT<T> Clamp(const VarT<T>& x, double lo, double hi);  // grad 0 outside
template <typename T>
VarT<T> Acos(const VarT<T>& x);
template <typename T>
VarT<T> Relu(const VarT<T>& x);
template <typename T>
VarT<T> Gelu(const VarT<T>& x);  // exact (erf), PyTorch's default
template <typename T>
VarT<T> Mish(const VarT<T>& x);
template <typename T>
VarT<T> Silu(const VarT<T>& x);
template <typename T>
VarT<T> Tanh(const VarT<T>& x);
template <typename T>
VarT<T> Sigmoid(const VarT<T>& x);
template <typename T>
VarT<T> Softplus(const VarT<T>& x);  // beta 1, linear above 20 as PyTorch
// Inverted dropout: zeroes with probability p, scales survivors by 1/(1-p); identity if !training.
template <typename T>
VarT<T> Dropout(const VarT<T>& x, double p, Rng& rng, bool training);

// --- ops_linalg.cc: products on Eigen's GEMM ----------------------------------------------
template <typename T>
VarT<T> MatMul(const VarT<T>& a, const VarT<T>& b);  // [..,M,K]·[K,N]
template <typename T>
VarT<T> BatchedMatMul(const VarT<T>& a, const VarT<T>& b);  // [B..,M,K]·[B..,K,N]
// x·wᵀ + b: x [.., in], w [out, in], b [out] or undefined (no bias).
template <typename T>
VarT<T> Linear(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b);

// --- ops_reduce.cc: reductions and normalised exponentials --------------------------------
template <typename T>
VarT<T> Sum(const VarT<T>& x, std::vector<int> axes, bool keepdim = false);
template <typename T>
VarT<T> Sum(const VarT<T>& x);  // all elements → rank 0
template <typename T>
VarT<T> Mean(const VarT<T>& x, std::vector<int> axes, bool keepdim = false);
template <typename T>
VarT<T> Mean(const VarT<T>& x);
template <typename T>
VarT<T> Max(const VarT<T>& x, int axis, bool keepdim = false);  // grad → first max
template <typename T>
VarT<T> Softmax(const VarT<T>& x, int axis);
template <typename T>
VarT<T> LogSoftmax(const VarT<T>& x, int axis);

// --- ops_norm.cc ---------------------------------------------------------------------------
// Normalises over the trailing w.shape() axes; w, b of that shape (b may be undefined).
template <typename T>
VarT<T> LayerNorm(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, double eps);
// x [N, C, *]; w, b [C].
// LLaMA's RMS norm over the last axis: x / √(mean(x²) + eps) · w, w [D] (no centring, no bias).
template <typename T>
VarT<T> RmsNorm(const VarT<T>& x, const VarT<T>& w, double eps);
template <typename T>
VarT<T> GroupNorm(const VarT<T>& x, int groups, const VarT<T>& w, const VarT<T>& b, double eps);

// --- ops_conv.cc: im2col + GEMM -------------------------------------------------------------
struct Conv2dArgs {
  int stride_h = 1, stride_w = 1, pad_h = 0, pad_w = 0, dilation_h = 1, dilation_w = 1;
};
// x [N, C, H, W], w [O, C, kh, kw], b [O] or undefined → [N, O, H', W'].
template <typename T>
VarT<T> Conv2d(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, const Conv2dArgs& args);
// x [N, C, L], w [O, C, k], b [O] or undefined → [N, O, L'].
template <typename T>
VarT<T> Conv1d(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, int stride = 1, int padding = 0, int dilation = 1);
// x [N, Cin, L], w [Cin, Cout, k] (PyTorch's layout), b [Cout] or undefined →
// [N, Cout, (L−1)·stride − 2·padding + dilation·(k−1) + output_padding + 1].
template <typename T>
VarT<T> ConvTranspose1d(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, int stride = 1, int padding = 0,
                        int output_padding = 0, int dilation = 1);

// --- ops_spatial.cc -------------------------------------------------------------------------
template <typename T>
VarT<T> UpsampleBilinear2x(const VarT<T>& x);  // [N,C,H,W] → [N,C,2H,2W], align_corners=False
template <typename T>
VarT<T> AvgPool2d(const VarT<T>& x, int kernel, int stride, int padding = 0);  // count_include_pad
// The spatial half of a k×k, stride-1, zero-padded ("same", k odd) convolution whose channel
// mixing is done already: z [N, k·k·O, H, W] holds, for each tap t = a·k + b, the O channels
// already weighted by that tap; y[n, o, i, j] = Σ_{a,b} z[n, t·O + o, i + a − k/2, j + b − k/2]
// (0 outside) → [N, O, H, W]. With a 1×1 conv to k·k·O channels in front, it is the conv itself;
// the point is that linear maps per channel (an upsampling) may sit between the two.
template <typename T>
VarT<T> TapSum(const VarT<T>& z, int k);
template <typename T>
VarT<T> GlobalAvgPool(const VarT<T>& x);  // [N, C, H, W] → [N, C]
// Expected cell centre under softmax(x) over the last two axes: [.., H, W] → [.., 2] = (u, v),
// u = (column + 0.5) / W and v = (row + 0.5) / H, both in (0, 1).
template <typename T>
VarT<T> SpatialSoftArgmax(const VarT<T>& x);

// The affordance readout (docs/design.md): per heatmap of logits x [N, H, W], K peaks by non-maximum
// suppression (each peak suppresses cells within `nms` cells, Chebyshev), then around each the
// windowed soft-argmax of the *global* softmax p over the (2·window+1)² cells: strength
// s_i = Σ_window p, (u_i, v_i) = Σ_window p·(cell centre) / s_i in (0, 1). Returns [N, K, 3]
// = (u, v, s). Differentiable in x with the peak positions held fixed (they move only when the
// arg-max changes).
template <typename T>
VarT<T> TopKReadout(const VarT<T>& x, int k, int window, int nms);

// --- ops_shape.cc: views, joins and indexing -----------------------------------------------
template <typename T>
VarT<T> Reshape(const VarT<T>& x, const Shape& shape);
template <typename T>
VarT<T> Permute(const VarT<T>& x, const std::vector<int>& order);
template <typename T>
VarT<T> Transpose(const VarT<T>& x, int a, int b);  // a Permute
template <typename T>
VarT<T> Slice(const VarT<T>& x, int axis, int64_t start, int64_t end, int64_t step = 1);
template <typename T>
VarT<T> Concat(const std::vector<VarT<T>>& xs, int axis);
template <typename T>
VarT<T> Stack(const std::vector<VarT<T>>& xs, int axis);
template <typename T>
VarT<T> IndexSelect(const VarT<T>& x, int axis, const std::vector<int64_t>& index);
// torch.gather: out[i..][j][k..] = x[i..][index[i..][j][k..]][k..] along axis; index has out's shape.
template <typename T>
VarT<T> Gather(const VarT<T>& x, int axis, const std::vector<int64_t>& index, const Shape& index_shape);
// weight [V, D], ids of shape ids_shape → ids_shape + [D].
template <typename T>
VarT<T> Embedding(const VarT<T>& weight, const std::vector<int64_t>& ids, const Shape& ids_shape);

// --- ops_attention.cc ----------------------------------------------------------------------
// Multi-head softmax(q·kᵀ/√d + mask)·v on the batch-first layout, heads interleaved in the last
// axis: q [B, S, H·D], k [B, L, H·D], v [B, L, H·Dv] → [B, S, H·Dv]. q, k, v may be views whose
// last axis is contiguous (slices of a packed qkv projection are read in place). mask is
// additive (−inf blocks), broadcastable to [B, H, S, L], or undefined.
template <typename T>
VarT<T> Attention(const VarT<T>& q, const VarT<T>& k, const VarT<T>& v, int heads, const TensorT<T>& mask);
// Rotary position embedding (RoFormer; the split-half form of SmolVLA's apply_rope): x [B, L, H·D],
// each head's first and second halves (x₁, x₂) rotated by the angles p/θ^(2i/D) of the token's
// position p (positions: B·L of them): [x₁ cos − x₂ sin, x₂ cos + x₁ sin].
template <typename T>
VarT<T> Rope(const VarT<T>& x, const std::vector<int64_t>& positions, int heads, double max_wavelength = 10000.0);
// The same rotation from angles computed once (MakeRopeTable) for every Rope over the same
// positions: a layer stack's queries and keys, a sampler's steps.
template <typename T>
struct RopeTable {
  TensorT<T> cos, sin;  // [tokens, head_dim / 2]
};
template <typename T>
RopeTable<T> MakeRopeTable(const std::vector<int64_t>& positions, int64_t head_dim, double max_wavelength = 10000.0);
template <typename T>
VarT<T> Rope(const VarT<T>& x, const RopeTable<T>& table, int heads);

// --- operators -------------------------------------------------------------------------------
template <typename T>
VarT<T> operator+(const VarT<T>& a, const VarT<T>& b) {
  return Add(a, b);
}
template <typename T>
VarT<T> operator-(const VarT<T>& a, const VarT<T>& b) {
  return Sub(a, b);
}
template <typename T>
VarT<T> operator*(const VarT<T>& a, const VarT<T>& b) {
  return Mul(a, b);
}
template <typename T>
VarT<T> operator/(const VarT<T>& a, const VarT<T>& b) {
  return Div(a, b);
}
template <typename T>
VarT<T> operator-(const VarT<T>& a) {
  return Neg(a);
}
template <typename T>
VarT<T> operator*(const VarT<T>& a, double s) {
  return Scale(a, s);
}
template <typename T>
VarT<T> operator*(double s, const VarT<T>& a) {
  return Scale(a, s);
}
template <typename T>
VarT<T> operator+(const VarT<T>& a, double s) {
  return AddScalar(a, s);
}

// A constant (no grad) Var from a tensor, and a trainable leaf.
template <typename T>
VarT<T> Constant(TensorT<T> t) {
  return VarT<T>(std::move(t), false);
}
template <typename T>
VarT<T> Parameter(TensorT<T> t) {
  return VarT<T>(std::move(t), true);
}

}  // namespace g2p
