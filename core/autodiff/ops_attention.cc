// Scaled dot-product multi-head attention, fused, on the batch-first layout the projections
// produce: q [B, S, H·D], k [B, L, H·D], v [B, L, H·Dv], heads interleaved in the last axis. Each
// (batch, head) is a pair of strided GEMMs, so no permute copies are made; q, k and v may be
// views (slices of one packed qkv projection) as long as their last axis is contiguous.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/tensor/broadcast.h"
#include "core/tensor/fast_exp.h"
#include "core/tensor/gemm.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// A [B, rows, H·D] operand read in place: the block of head h in batch b starts at
// data + b·batch_stride + h·D and has row stride row_stride.
template <typename T>
struct HeadView {
  TensorT<T> t;  // keeps the storage alive
  int64_t batch_stride, row_stride;

  explicit HeadView(const TensorT<T>& x) : t(x.strides()[2] == 1 ? x : x.Contiguous()) {
    batch_stride = t.strides()[0];
    row_stride = t.strides()[1];
  }
  const T* at(int64_t b, int64_t h, int64_t d) const { return t.data() + b * batch_stride + h * d; }
};

// Adds the (broadcast) mask slice of head (b, h) to scores [S, L].
template <typename T>
void AddMask(const TensorT<T>& mask, const Shape& mstr, int64_t b, int64_t h, int64_t s, int64_t l, T* scores) {
  const T* m = mask.data() + b * mstr[0] + h * mstr[1];
  for (int64_t i = 0; i < s; ++i) {
    const T* row = m + i * mstr[2];
    T* out = scores + i * l;
    if (mstr[3] == 1) {  // a contiguous mask row: a loop the compiler vectorises
      for (int64_t j = 0; j < l; ++j) out[j] += row[j];
    } else {
      for (int64_t j = 0; j < l; ++j) out[j] += row[j * mstr[3]];
    }
  }
}

// Reductions of a row in 16 lanes (lane i takes elements i, i + 16, …), then the lanes and the
// leftover in order: the compiler vectorises the lanes, where one running sum or maximum is a
// chain of dependent scalar operations (most of softmax's time at attention's row lengths).
// Deterministic; rounded differently from a running sum.
constexpr int kReduceLanes = 16;

template <typename T, typename Step>
T ReduceRow(int64_t n, T init, Step step) {
  T acc[kReduceLanes];
  std::fill(acc, acc + kReduceLanes, init);
  const int64_t body = n / kReduceLanes * kReduceLanes;
  for (int64_t j = 0; j < body; j += kReduceLanes)
    for (int i = 0; i < kReduceLanes; ++i) acc[i] = step(acc[i], j + i);
  T out = init;
  for (int i = 0; i < kReduceLanes; ++i) out = step.Combine(out, acc[i]);
  for (int64_t j = body; j < n; ++j) out = step(out, j);
  return out;
}

template <typename T>
T RowMax(const T* x, int64_t n) {
  struct {
    const T* x;
    T operator()(T a, int64_t j) const { return std::max(a, x[j]); }
    T Combine(T a, T b) const { return std::max(a, b); }
  } step{x};
  return ReduceRow<T>(n, -std::numeric_limits<T>::infinity(), step);
}

template <typename T>
T RowDot(const T* a, const T* b, int64_t n) {
  struct {
    const T *a, *b;
    T operator()(T s, int64_t j) const { return s + a[j] * b[j]; }
    T Combine(T s, T t) const { return s + t; }
  } step{a, b};
  return ReduceRow<T>(n, T(0), step);
}

template <typename T>
T RowSum(const T* x, int64_t n) {
  struct {
    const T* x;
    T operator()(T s, int64_t j) const { return s + x[j]; }
    T Combine(T s, T t) const { return s + t; }
  } step{x};
  return ReduceRow<T>(n, T(0), step);
}

// Row softmax in place; a row masked everywhere (all −inf) becomes zeros rather than NaN.
template <typename T>
void SoftmaxRows(T* x, int64_t rows, int64_t cols) {
  for (int64_t i = 0; i < rows; ++i) {
    T* r = x + i * cols;
    const T mx = RowMax(r, cols);
    if (mx == -std::numeric_limits<T>::infinity()) {
      std::fill(r, r + cols, T(0));
      continue;
    }
    for (int64_t j = 0; j < cols; ++j) r[j] = ExpOf(r[j] - mx);  // vectorised
    const T inv = T(1) / RowSum(r, cols);
    for (int64_t j = 0; j < cols; ++j) r[j] *= inv;
  }
}

}  // namespace

template <typename T>
VarT<T> Attention(const VarT<T>& q, const VarT<T>& k, const VarT<T>& v, int heads, const TensorT<T>& mask) {
  G2P_CHECK(q.dim() == 3 && k.dim() == 3 && v.dim() == 3 && heads > 0, ToString(q.shape()), ToString(k.shape()),
            ToString(v.shape()), heads);
  const int64_t nb = q.size(0), s = q.size(1), l = k.size(1), nh = heads;
  G2P_CHECK(q.size(2) % nh == 0 && v.size(2) % nh == 0 && k.size(2) == q.size(2) && k.size(0) == nb &&
                v.size(0) == nb && v.size(1) == l,
            ToString(q.shape()), ToString(k.shape()), ToString(v.shape()), heads);
  const int64_t d = q.size(2) / nh, dv = v.size(2) / nh, e = q.size(2), ev = v.size(2);
  Shape mstr;
  TensorT<T> mc;
  if (mask.defined()) {
    mc = mask.Contiguous();
    G2P_CHECK(mc.dim() <= 4, ToString(mc.shape()));
    mstr = BroadcastStrides(mc.shape(), {nb, nh, s, l});
  }
  const HeadView<T> qv(q.value()), kv(k.value()), vv(v.value());
  const T scale = static_cast<T>(1.0 / std::sqrt(static_cast<double>(d)));
  TensorT<T> prob = TensorT<T>::Empty({nb, nh, s, l}), y = TensorT<T>::Empty({nb, s, ev});
  ParallelFor(nb * nh, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t bh = lo; bh < hi; ++bh) {
      const int64_t b = bh / nh, h = bh % nh;
      T* p = prob.data() + bh * s * l;
      GemmSerial<T>(false, true, s, l, d, scale, qv.at(b, h, d), qv.row_stride, kv.at(b, h, d), kv.row_stride, T(0), p,
                    l);
      if (mc.defined()) AddMask(mc, mstr, b, h, s, l, p);
      SoftmaxRows(p, s, l);
      GemmSerial<T>(false, false, s, dv, l, T(1), p, l, vv.at(b, h, dv), vv.row_stride, T(0),
                    y.data() + b * s * ev + h * dv, ev);
    }
  });
  return MakeVar<T>(Op::kAttention, y, {q, k, v}, [=](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dq = TensorT<T>::Empty({nb, s, e}), dk = TensorT<T>::Empty({nb, l, e}),
               dvv = TensorT<T>::Empty({nb, l, ev});
    ParallelFor(nb * nh, 1, [&](int64_t lo, int64_t hi) {
      TensorT<T> ds = TensorT<T>::Empty({s, l});
      for (int64_t bh = lo; bh < hi; ++bh) {
        const int64_t b = bh / nh, h = bh % nh;
        const T* p = prob.data() + bh * s * l;
        const T* gi = g.data() + b * s * ev + h * dv;  // row stride ev
        T* dsp = ds.data();
        // dV = Pᵀ·G;  dP = G·Vᵀ;  dS = P ⊙ (dP − rowsum(dP ⊙ P));  dQ = dS·K·scale;  dK = dSᵀ·Q·scale
        GemmSerial<T>(true, false, l, dv, s, T(1), p, l, gi, ev, T(0), dvv.data() + b * l * ev + h * dv, ev);
        GemmSerial<T>(false, true, s, l, dv, T(1), gi, ev, vv.at(b, h, dv), vv.row_stride, T(0), dsp, l);
        for (int64_t i = 0; i < s; ++i) {
          const T dot = RowDot(dsp + i * l, p + i * l, l);
          for (int64_t j = 0; j < l; ++j) dsp[i * l + j] = p[i * l + j] * (dsp[i * l + j] - dot);
        }
        GemmSerial<T>(false, false, s, d, l, scale, dsp, l, kv.at(b, h, d), kv.row_stride, T(0),
                      dq.data() + b * s * e + h * d, e);
        GemmSerial<T>(true, false, l, d, s, scale, dsp, l, qv.at(b, h, d), qv.row_stride, T(0),
                      dk.data() + b * l * e + h * d, e);
      }
    });
    out.Take(0, std::move(dq));
    out.Take(1, std::move(dk));
    out.Take(2, std::move(dvv));
  });
}

namespace {

// y = R(±θ)·x per head and pair (x₁ᵢ, x₂ᵢ): sign +1 rotates forward, −1 back (the backward pass,
// Rᵀ = R(−θ)).
template <typename T>
void Rotate(const T* x, const TensorT<T>& cos_t, const TensorT<T>& sin_t, int64_t tokens, int64_t heads, int64_t half,
            T sign, T* y) {
  for (int64_t t = 0; t < tokens; ++t) {
    const T* c = cos_t.data() + t * half;
    const T* s = sin_t.data() + t * half;
    for (int64_t h = 0; h < heads; ++h) {
      const int64_t o = (t * heads + h) * 2 * half;
      for (int64_t i = 0; i < half; ++i) {
        const T x1 = x[o + i], x2 = x[o + half + i];
        y[o + i] = x1 * c[i] - sign * x2 * s[i];
        y[o + half + i] = x2 * c[i] + sign * x1 * s[i];
      }
    }
  }
}

}  // namespace

template <typename T>
RopeTable<T> MakeRopeTable(const std::vector<int64_t>& positions, int64_t head_dim, double max_wavelength) {
  G2P_CHECK(head_dim > 0 && head_dim % 2 == 0, head_dim);
  const int64_t n = static_cast<int64_t>(positions.size()), half = head_dim / 2;
  RopeTable<T> t{TensorT<T>::Empty({n, half}), TensorT<T>::Empty({n, half})};
  std::vector<double> inverse(half);
  for (int64_t i = 0; i < half; ++i) inverse[i] = std::pow(max_wavelength, -2.0 * static_cast<double>(i) / head_dim);
  for (int64_t k = 0; k < n; ++k)
    for (int64_t i = 0; i < half; ++i) {
      const double radians = static_cast<double>(positions[k]) * inverse[i];
      t.cos.data()[k * half + i] = static_cast<T>(std::cos(radians));
      t.sin.data()[k * half + i] = static_cast<T>(std::sin(radians));
    }
  return t;
}

template <typename T>
VarT<T> Rope(const VarT<T>& x, const std::vector<int64_t>& positions, int heads, double max_wavelength) {
  G2P_CHECK(x.dim() == 3 && heads > 0 && x.size(2) % (2 * heads) == 0, ToString(x.shape()), heads);
  return Rope(x, MakeRopeTable<T>(positions, x.size(2) / heads, max_wavelength), heads);
}

template <typename T>
VarT<T> Rope(const VarT<T>& x, const RopeTable<T>& table, int heads) {
  G2P_CHECK(x.dim() == 3 && heads > 0 && x.size(2) % (2 * heads) == 0, ToString(x.shape()), heads);
  const int64_t tokens = x.size(0) * x.size(1), half = x.size(2) / heads / 2;
  G2P_CHECK(table.cos.dim() == 2 && table.cos.size(0) == tokens && table.cos.size(1) == half,
            ToString(table.cos.shape()), tokens, half);
  const TensorT<T> cos_t = table.cos, sin_t = table.sin;
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty(xv.shape());
  Rotate(xv.data(), cos_t, sin_t, tokens, heads, half, T(1), y.data());
  return MakeVar<T>(Op::kRope, y, {x},
                    [cos_t, sin_t, tokens, heads, half](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      const TensorT<T> gc = g.Contiguous();
                      TensorT<T> dx = TensorT<T>::Empty(gc.shape());
                      Rotate(gc.data(), cos_t, sin_t, tokens, static_cast<int64_t>(heads), half, T(-1), dx.data());
                      out.Take(0, std::move(dx));
                    });
}

#define G2P_INST(T)                                                                                   \
  template VarT<T> Attention(const VarT<T>&, const VarT<T>&, const VarT<T>&, int, const TensorT<T>&); \
  template VarT<T> Rope(const VarT<T>&, const std::vector<int64_t>&, int, double);                    \
  template RopeTable<T> MakeRopeTable(const std::vector<int64_t>&, int64_t, double);                  \
  template VarT<T> Rope(const VarT<T>&, const RopeTable<T>&, int);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
