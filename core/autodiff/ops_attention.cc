// Scaled dot-product attention, fused: one op per call, softmax probabilities kept for backward.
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
VarT<T> Attention(const VarT<T>& q, const VarT<T>& k, const VarT<T>& v, const TensorT<T>& mask) {
  G2P_CHECK(q.dim() == 4 && k.dim() == 4 && v.dim() == 4, ToString(q.shape()), ToString(k.shape()),
            ToString(v.shape()));
  const int64_t nb = q.size(0), nh = q.size(1), s = q.size(2), d = q.size(3), l = k.size(2), dv = v.size(3);
  G2P_CHECK(
      k.size(0) == nb && k.size(1) == nh && k.size(3) == d && v.size(0) == nb && v.size(1) == nh && v.size(2) == l,
      ToString(q.shape()), ToString(k.shape()), ToString(v.shape()));
  Shape mstr;
  TensorT<T> mc;
  if (mask.defined()) {
    mc = mask.Contiguous();
    G2P_CHECK(mc.dim() <= 4, ToString(mc.shape()));
    mstr = BroadcastStrides(mc.shape(), {nb, nh, s, l});
  }
  const TensorT<T> qv = q.value().Contiguous(), kv = k.value().Contiguous(), vv = v.value().Contiguous();
  const T scale = static_cast<T>(1.0 / std::sqrt(static_cast<double>(d)));
  TensorT<T> prob = TensorT<T>::Empty({nb, nh, s, l}), y = TensorT<T>::Empty({nb, nh, s, dv});
  ParallelFor(nb * nh, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t bh = lo; bh < hi; ++bh) {
      T* p = prob.data() + bh * s * l;
      GemmSerial<T>(false, true, s, l, d, scale, qv.data() + bh * s * d, d, kv.data() + bh * l * d, d, T(0), p, l);
      if (mc.defined()) AddMask(mc, mstr, bh / nh, bh % nh, s, l, p);
      SoftmaxRows(p, s, l);
      GemmSerial<T>(false, false, s, dv, l, T(1), p, l, vv.data() + bh * l * dv, dv, T(0), y.data() + bh * s * dv, dv);
    }
  });
  return MakeVar<T>(Op::kAttention, y, {q, k, v}, [=](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dq = TensorT<T>::Empty(qv.shape()), dk = TensorT<T>::Empty(kv.shape()),
               dvv = TensorT<T>::Empty(vv.shape());
    ParallelFor(nb * nh, 1, [&](int64_t lo, int64_t hi) {
      std::vector<T> ds(s * l);
      for (int64_t bh = lo; bh < hi; ++bh) {
        const T* p = prob.data() + bh * s * l;
        const T* gi = g.data() + bh * s * dv;
        // dV = Pᵀ·G;  dP = G·Vᵀ;  dS = P ⊙ (dP − rowsum(dP ⊙ P));  dQ = dS·K·scale;  dK = dSᵀ·Q·scale
        GemmSerial<T>(true, false, l, dv, s, T(1), p, l, gi, dv, T(0), dvv.data() + bh * l * dv, dv);
        GemmSerial<T>(false, true, s, l, dv, T(1), gi, dv, vv.data() + bh * l * dv, dv, T(0), ds.data(), l);
        for (int64_t i = 0; i < s; ++i) {
          T dot = 0;
          for (int64_t j = 0; j < l; ++j) dot += ds[i * l + j] * p[i * l + j];
          for (int64_t j = 0; j < l; ++j) ds[i * l + j] = p[i * l + j] * (ds[i * l + j] - dot);
        }
        GemmSerial<T>(false, false, s, d, l, scale, ds.data(), l, kv.data() + bh * l * d, d, T(0),
                      dq.data() + bh * s * d, d);
        GemmSerial<T>(true, false, l, d, s, scale, ds.data(), l, qv.data() + bh * s * d, d, T(0),
                      dk.data() + bh * l * d, d);
      }
    });
    out.Take(0, std::move(dq));
    out.Take(1, std::move(dk));
    out.Take(2, std::move(dvv));
  });
}

#define G2P_INST(T) template VarT<T> Attention(const VarT<T>&, const VarT<T>&, const VarT<T>&, const TensorT<T>&);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
