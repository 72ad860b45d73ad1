// Matrix products: matmul, batched matmul and the fused linear layer, all on Gemm (Eigen).
#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/tensor/gemm.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

Shape WithLast(Shape s, int64_t last) {
  s.back() = last;
  return s;
}

}  // namespace

template <typename T>
VarT<T> MatMul(const VarT<T>& a, const VarT<T>& b) {
  G2P_CHECK(a.dim() >= 2 && b.dim() == 2 && a.shape().back() == b.size(0), ToString(a.shape()), ToString(b.shape()));
  const TensorT<T> av = a.value().Contiguous(), bv = b.value().Contiguous();
  const int64_t k = b.size(0), n = b.size(1), rows = av.numel() / k;
  TensorT<T> y = TensorT<T>::Empty(WithLast(a.shape(), n));
  Gemm<T>(false, false, rows, n, k, T(1), av.data(), k, bv.data(), n, T(0), y.data(), n);
  return MakeVar<T>(Op::kMatMul, y, {a, b}, [av, bv, rows, n, k](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    if (out.needs(0)) {  // dA = G·Bᵀ
      TensorT<T> da = TensorT<T>::Empty(av.shape());
      Gemm<T>(false, true, rows, k, n, T(1), g.data(), n, bv.data(), n, T(0), da.data(), k);
      out.Take(0, std::move(da));
    }
    if (out.needs(1)) {  // dB = Aᵀ·G
      TensorT<T> db = TensorT<T>::Empty(bv.shape());
      Gemm<T>(true, false, k, n, rows, T(1), av.data(), k, g.data(), n, T(0), db.data(), n);
      out.Take(1, std::move(db));
    }
  });
}

template <typename T>
VarT<T> BatchedMatMul(const VarT<T>& a, const VarT<T>& b) {
  const int r = a.dim();
  G2P_CHECK(r >= 3 && b.dim() == r && a.shape().back() == b.size(-2), ToString(a.shape()), ToString(b.shape()));
  for (int d = 0; d < r - 2; ++d) G2P_CHECK(a.size(d) == b.size(d), ToString(a.shape()), ToString(b.shape()));
  const TensorT<T> av = a.value().Contiguous(), bv = b.value().Contiguous();
  const int64_t m = a.size(-2), k = a.size(-1), n = b.size(-1), batch = av.numel() / (m * k);
  TensorT<T> y = TensorT<T>::Empty(WithLast(a.shape(), n));
  ParallelFor(batch, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i)
      GemmSerial<T>(false, false, m, n, k, T(1), av.data() + i * m * k, k, bv.data() + i * k * n, n, T(0),
                    y.data() + i * m * n, n);
  });
  return MakeVar<T>(Op::kBatchedMatMul, y, {a, b},
                    [av, bv, m, n, k, batch](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> da, db;
                      if (out.needs(0)) da = TensorT<T>::Empty(av.shape());
                      if (out.needs(1)) db = TensorT<T>::Empty(bv.shape());
                      ParallelFor(batch, 1, [&](int64_t lo, int64_t hi) {
                        for (int64_t i = lo; i < hi; ++i) {
                          const T* gi = g.data() + i * m * n;
                          if (da.defined())
                            GemmSerial<T>(false, true, m, k, n, T(1), gi, n, bv.data() + i * k * n, n, T(0),
                                          da.data() + i * m * k, k);
                          if (db.defined())
                            GemmSerial<T>(true, false, k, n, m, T(1), av.data() + i * m * k, k, gi, n, T(0),
                                          db.data() + i * k * n, n);
                        }
                      });
                      if (da.defined()) out.Take(0, std::move(da));
                      if (db.defined()) out.Take(1, std::move(db));
                    });
}

template <typename T>
VarT<T> Linear(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b) {
  G2P_CHECK(w.dim() == 2 && x.dim() >= 1 && x.shape().back() == w.size(1), ToString(x.shape()), ToString(w.shape()));
  const int64_t in = w.size(1), outf = w.size(0);
  if (b.defined()) G2P_CHECK(b.shape() == Shape{outf}, ToString(b.shape()), outf);
  const TensorT<T> xv = x.value().Contiguous(), wv = w.value().Contiguous();
  const int64_t rows = xv.numel() / in;
  TensorT<T> y = TensorT<T>::Empty(WithLast(x.shape(), outf));
  if (b.defined())
    GemmBias<T>(false, true, rows, outf, in, xv.data(), in, wv.data(), in, b.value().data(), y.data(), outf);
  else
    Gemm<T>(false, true, rows, outf, in, T(1), xv.data(), in, wv.data(), in, T(0), y.data(), outf);
  std::vector<VarT<T>> inputs = {x, w};
  if (b.defined()) inputs.push_back(b);
  return MakeVar<T>(Op::kLinear, y, inputs,
                    [xv, wv, rows, in, outf](const TensorT<T>& g, const In<T>& ins, GradSink<T>& out) {
                      if (out.needs(0)) {  // dX = G·W
                        TensorT<T> dx = TensorT<T>::Empty(xv.shape());
                        Gemm<T>(false, false, rows, in, outf, T(1), g.data(), outf, wv.data(), in, T(0), dx.data(), in);
                        out.Take(0, std::move(dx));
                      }
                      if (out.needs(1)) {  // dW = Gᵀ·X
                        TensorT<T> dw = TensorT<T>::Empty(wv.shape());
                        Gemm<T>(true, false, outf, in, rows, T(1), g.data(), outf, xv.data(), in, T(0), dw.data(), in);
                        out.Take(1, std::move(dw));
                      }
                      if (ins.size() == 3 && out.needs(2)) {  // db = Σ_rows G, split by columns (same bits)
                        TensorT<T> db = TensorT<T>::Zeros({outf});
                        ParallelFor(outf, 64, [&](int64_t j0, int64_t j1) {
                          for (int64_t r = 0; r < rows; ++r)
                            for (int64_t j = j0; j < j1; ++j) db.data()[j] += g.data()[r * outf + j];
                        });
                        out.Take(2, std::move(db));
                      }
                    });
}

#define G2P_INST(T)                                               \
  template VarT<T> MatMul(const VarT<T>&, const VarT<T>&);        \
  template VarT<T> BatchedMatMul(const VarT<T>&, const VarT<T>&); \
  template VarT<T> Linear(const VarT<T>&, const VarT<T>&, const VarT<T>&);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
