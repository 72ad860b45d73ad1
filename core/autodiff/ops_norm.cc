// Normalisation layers: layer norm over trailing axes, RMS norm over the last, group norm over channel groups.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// Rows of `len` elements per parallel chunk: about 8 K elements.
int64_t RowGrain(int64_t len) {
  return std::max<int64_t>(1, 8192 / std::max<int64_t>(len, 1));
}

// A weight gradient's sum over rows, split by columns: each column still sums its rows in order,
// so the bits do not depend on the thread count (a split by rows would need partial sums).
void ForColumnBlocks(int64_t columns, const std::function<void(int64_t, int64_t)>& body) {
  ParallelFor(columns, 16, body);
}

// Normalises each of `groups` runs of `len` elements: xhat = (x − μ)·rstd, stores rstd per run.
template <typename T>
void Standardise(const T* x, T* xhat, T* rstd, int64_t groups, int64_t len, double eps) {
  ParallelFor(groups, RowGrain(len), [&](int64_t lo, int64_t hi) {
    for (int64_t gi = lo; gi < hi; ++gi) {
      const T* r = x + gi * len;
      double mean = 0, var = 0;
      for (int64_t j = 0; j < len; ++j) mean += r[j];
      mean /= len;
      for (int64_t j = 0; j < len; ++j) var += (r[j] - mean) * (r[j] - mean);
      var /= len;  // biased, as PyTorch
      const T rs = static_cast<T>(1.0 / std::sqrt(var + eps));
      rstd[gi] = rs;
      for (int64_t j = 0; j < len; ++j) xhat[gi * len + j] = static_cast<T>((r[j] - mean)) * rs;
    }
  });
}

// dx for one run given dxhat: rstd·(dxhat − mean(dxhat) − xhat·mean(dxhat⊙xhat)).
template <typename T>
void StandardiseBackward(const T* dxhat, const T* xhat, T rstd, int64_t len, T* dx) {
  T m1 = 0, m2 = 0;
  for (int64_t j = 0; j < len; ++j) {
    m1 += dxhat[j];
    m2 += dxhat[j] * xhat[j];
  }
  m1 /= len;
  m2 /= len;
  for (int64_t j = 0; j < len; ++j) dx[j] = rstd * (dxhat[j] - m1 - xhat[j] * m2);
}

}  // namespace

template <typename T>
VarT<T> LayerNorm(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, double eps) {
  const int nd = w.dim();
  G2P_CHECK(x.dim() >= nd, ToString(x.shape()), ToString(w.shape()));
  for (int d = 0; d < nd; ++d)
    G2P_CHECK(x.size(x.dim() - nd + d) == w.size(d), ToString(x.shape()), ToString(w.shape()));
  G2P_CHECK(!b.defined() || b.shape() == w.shape(), ToString(b.shape()), ToString(w.shape()));
  const TensorT<T> xv = x.value().Contiguous();
  const int64_t len = w.value().numel(), rows = xv.numel() / len;
  TensorT<T> xhat = TensorT<T>::Empty(xv.shape()), rstd = TensorT<T>::Empty({rows});
  Standardise(xv.data(), xhat.data(), rstd.data(), rows, len, eps);
  TensorT<T> y = TensorT<T>::Empty(xv.shape());
  const T* pw = w.value().data();
  const T* pb = b.defined() ? b.value().data() : nullptr;
  ParallelFor(rows, RowGrain(len), [&](int64_t lo, int64_t hi) {
    for (int64_t r = lo; r < hi; ++r)
      for (int64_t j = 0; j < len; ++j) y.data()[r * len + j] = xhat.data()[r * len + j] * pw[j] + (pb ? pb[j] : T(0));
  });
  std::vector<VarT<T>> inputs = {x, w};
  if (b.defined()) inputs.push_back(b);
  return MakeVar<T>(
      Op::kLayerNorm, y, inputs, [xhat, rstd, rows, len](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
        const T* pw = in[1].value().data();
        if (out.needs(0)) {
          TensorT<T> dx = TensorT<T>::Empty(xhat.shape());
          ParallelFor(rows, RowGrain(len), [&](int64_t lo, int64_t hi) {
            std::vector<T> dxhat(len);
            for (int64_t r = lo; r < hi; ++r) {
              for (int64_t j = 0; j < len; ++j) dxhat[j] = g.data()[r * len + j] * pw[j];
              StandardiseBackward(dxhat.data(), xhat.data() + r * len, rstd.data()[r], len, dx.data() + r * len);
            }
          });
          out.Take(0, std::move(dx));
        }
        if (out.needs(1) || (in.size() == 3 && out.needs(2))) {
          TensorT<T> dw = TensorT<T>::Zeros(in[1].shape()), db = TensorT<T>::Zeros(in[1].shape());
          ForColumnBlocks(len, [&](int64_t j0, int64_t j1) {
            for (int64_t r = 0; r < rows; ++r)
              for (int64_t j = j0; j < j1; ++j) {
                dw.data()[j] += g.data()[r * len + j] * xhat.data()[r * len + j];
                db.data()[j] += g.data()[r * len + j];
              }
          });
          out.Take(1, std::move(dw));
          if (in.size() == 3) out.Take(2, std::move(db));
        }
      });
}

template <typename T>
VarT<T> RmsNorm(const VarT<T>& x, const VarT<T>& w, double eps) {
  G2P_CHECK(w.dim() == 1 && x.dim() >= 1 && x.size(x.dim() - 1) == w.size(0), ToString(x.shape()), ToString(w.shape()));
  const TensorT<T> xv = x.value().Contiguous();
  const int64_t len = w.size(0), rows = xv.numel() / len;
  TensorT<T> y = TensorT<T>::Empty(xv.shape()), rrms = TensorT<T>::Empty({rows});
  const T* px = xv.data();
  const T* pw = w.value().data();
  ParallelFor(rows, RowGrain(len), [&](int64_t lo, int64_t hi) {
    for (int64_t r = lo; r < hi; ++r) {
      double ms = 0;
      for (int64_t j = 0; j < len; ++j) ms += static_cast<double>(px[r * len + j]) * px[r * len + j];
      const T rr = static_cast<T>(1.0 / std::sqrt(ms / len + eps));
      rrms.data()[r] = rr;
      for (int64_t j = 0; j < len; ++j) y.data()[r * len + j] = px[r * len + j] * rr * pw[j];
    }
  });
  // dx = r·(g⊙w) − r³/D · x · Σ(g⊙w⊙x); dw = Σ_rows g⊙x·r.
  return MakeVar<T>(Op::kRmsNorm, y, {x, w},
                    [xv, rrms, rows, len](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
                      const T* pw = in[1].value().data();
                      const T* px = xv.data();
                      const TensorT<T> gc = g.Contiguous();
                      const T* pg = gc.data();
                      if (out.needs(0)) {
                        TensorT<T> dx = TensorT<T>::Empty(xv.shape());
                        ParallelFor(rows, RowGrain(len), [&](int64_t lo, int64_t hi) {
                          for (int64_t r = lo; r < hi; ++r) {
                            const T rr = rrms.data()[r];
                            T dot = 0;
                            for (int64_t j = 0; j < len; ++j) dot += pg[r * len + j] * pw[j] * px[r * len + j];
                            const T k = rr * rr * rr * dot / static_cast<T>(len);
                            for (int64_t j = 0; j < len; ++j)
                              dx.data()[r * len + j] = rr * pg[r * len + j] * pw[j] - k * px[r * len + j];
                          }
                        });
                        out.Take(0, std::move(dx));
                      }
                      if (out.needs(1)) {
                        TensorT<T> dw = TensorT<T>::Zeros({len});
                        ForColumnBlocks(len, [&](int64_t j0, int64_t j1) {
                          for (int64_t r = 0; r < rows; ++r)
                            for (int64_t j = j0; j < j1; ++j)
                              dw.data()[j] += pg[r * len + j] * px[r * len + j] * rrms.data()[r];
                        });
                        out.Take(1, std::move(dw));
                      }
                    });
}

template <typename T>
VarT<T> GroupNorm(const VarT<T>& x, int groups, const VarT<T>& w, const VarT<T>& b, double eps) {
  G2P_CHECK(x.dim() >= 2 && groups > 0 && x.size(1) % groups == 0, ToString(x.shape()), groups);
  const int64_t n = x.size(0), c = x.size(1);
  G2P_CHECK(w.shape() == Shape{c} && b.shape() == Shape{c}, ToString(w.shape()), ToString(b.shape()), c);
  const TensorT<T> xv = x.value().Contiguous();
  const int64_t spatial = xv.numel() / (n * c), len = c / groups * spatial;
  TensorT<T> xhat = TensorT<T>::Empty(xv.shape()), rstd = TensorT<T>::Empty({n * groups});
  Standardise(xv.data(), xhat.data(), rstd.data(), n * groups, len, eps);
  TensorT<T> y = TensorT<T>::Empty(xv.shape());
  ParallelFor(n * c, RowGrain(spatial), [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      const int64_t ch = i % c;
      for (int64_t s = 0; s < spatial; ++s)
        y.data()[i * spatial + s] = xhat.data()[i * spatial + s] * w.value().data()[ch] + b.value().data()[ch];
    }
  });
  return MakeVar<T>(Op::kGroupNorm, y, {x, w, b},
                    [xhat, rstd, n, c, groups, spatial, len](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
                      const T* pw = in[1].value().data();
                      if (out.needs(0)) {
                        TensorT<T> dx = TensorT<T>::Empty(xhat.shape());
                        ParallelFor(n * groups, 1, [&](int64_t lo, int64_t hi) {
                          std::vector<T> dxhat(len);
                          for (int64_t gi = lo; gi < hi; ++gi) {
                            const int64_t c0 = (gi % groups) * (c / groups);
                            for (int64_t j = 0; j < len; ++j) dxhat[j] = g.data()[gi * len + j] * pw[c0 + j / spatial];
                            StandardiseBackward(dxhat.data(), xhat.data() + gi * len, rstd.data()[gi], len,
                                                dx.data() + gi * len);
                          }
                        });
                        out.Take(0, std::move(dx));
                      }
                      TensorT<T> dw = TensorT<T>::Zeros({c}), db = TensorT<T>::Zeros({c});
                      ForColumnBlocks(c, [&](int64_t c0, int64_t c1) {
                        for (int64_t i0 = 0; i0 < n * c; i0 += c)
                          for (int64_t i = i0 + c0; i < i0 + c1; ++i)
                            for (int64_t s = 0; s < spatial; ++s) {
                              dw.data()[i % c] += g.data()[i * spatial + s] * xhat.data()[i * spatial + s];
                              db.data()[i % c] += g.data()[i * spatial + s];
                            }
                      });
                      out.Take(1, std::move(dw));
                      out.Take(2, std::move(db));
                    });
}

#define G2P_INST(T)                                                                   \
  template VarT<T> LayerNorm(const VarT<T>&, const VarT<T>&, const VarT<T>&, double); \
  template VarT<T> RmsNorm(const VarT<T>&, const VarT<T>&, double);                   \
  template VarT<T> GroupNorm(const VarT<T>&, int, const VarT<T>&, const VarT<T>&, double);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
