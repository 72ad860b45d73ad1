// Scaled dot-product multi-head attention, fused, on the batch-first layout the projections
// produce: q [B, S, H·D], k [B, L, H·D], v [B, L, H·Dv], heads interleaved in the last axis. Each
// (batch, head) is a pair of strided GEMMs, so no permute copies are made; q, k and v may be
// views (slices of one packed qkv projection) as long as their last axis is contiguous.
#include <cmath>
#include <limits>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/tensor/broadcast.h"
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
  for (int64_t i = 0; i < s; ++i)
    for (int64_t j = 0; j < l; ++j) scores[i * l + j] += m[i * mstr[2] + j * mstr[3]];
}

// Row softmax in place; a row masked everywhere (all −inf) becomes zeros rather than NaN.
template <typename T>
void SoftmaxRows(T* x, int64_t rows, int64_t cols) {
  for (int64_t i = 0; i < rows; ++i) {
    T* r = x + i * cols;
    T mx = -std::numeric_limits<T>::infinity();
    for (int64_t j = 0; j < cols; ++j) mx = std::max(mx, r[j]);
    if (mx == -std::numeric_limits<T>::infinity()) {
      std::fill(r, r + cols, T(0));
      continue;
    }
    T sum = 0;
    for (int64_t j = 0; j < cols; ++j) sum += (r[j] = std::exp(r[j] - mx));
    const T inv = T(1) / sum;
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
          T dot = 0;
          for (int64_t j = 0; j < l; ++j) dot += dsp[i * l + j] * p[i * l + j];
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

#define G2P_INST(T) template VarT<T> Attention(const VarT<T>&, const VarT<T>&, const VarT<T>&, int, const TensorT<T>&);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
