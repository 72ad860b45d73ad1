// Reductions (sum, mean, max) and the normalised exponentials (softmax, log-softmax).
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/tensor/broadcast.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// The input shape with the reduced axes set to 1, and the output shape (keepdim or not).
struct ReducedShapes {
  Shape keep, out;
  int64_t count = 1;  // elements folded into each output
};

ReducedShapes Reduced(const Shape& in, std::vector<int> axes, bool keepdim) {
  const int rank = static_cast<int>(in.size());
  std::vector<bool> reduce(rank, axes.empty());
  for (int a : axes) reduce[NormalizeAxis(a, rank)] = true;
  ReducedShapes r;
  for (int d = 0; d < rank; ++d) {
    r.keep.push_back(reduce[d] ? 1 : in[d]);
    if (reduce[d]) r.count *= in[d];
    if (!reduce[d] || keepdim) r.out.push_back(reduce[d] ? 1 : in[d]);
  }
  return r;
}

template <typename T>
VarT<T> SumImpl(Op op, const VarT<T>& x, std::vector<int> axes, bool keepdim, double scale) {
  const ReducedShapes r = Reduced(x.shape(), std::move(axes), keepdim);
  TensorT<T> y = SumToShape(x.value(), r.keep).Clone();
  if (scale != 1.0)
    for (int64_t i = 0, n = y.numel(); i < n; ++i) y.data()[i] *= static_cast<T>(scale);
  y = y.Reshape(r.out);
  return MakeVar<T>(op, y, {x}, [r, scale, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dx = ExpandTo(g.Reshape(r.keep), xs);
    if (dx.data() == g.data()) dx = dx.Clone();
    if (scale != 1.0)
      for (int64_t i = 0, n = dx.numel(); i < n; ++i) dx.data()[i] *= static_cast<T>(scale);
    out.Take(0, std::move(dx));
  });
}

// Softmax along an axis of [outer, n, inner]: y = exp(x − max) / Σ exp(x − max).
template <typename T>
TensorT<T> SoftmaxForward(const TensorT<T>& x, const AxisSplit& s, bool log) {
  TensorT<T> y = TensorT<T>::Empty(x.shape());
  const T* px = x.data();
  T* py = y.data();
  ParallelFor(s.outer * s.inner, std::max<int64_t>(1, 4096 / s.n), [&](int64_t lo, int64_t hi) {
    for (int64_t row = lo; row < hi; ++row) {
      const int64_t o = row / s.inner, i = row % s.inner, base = o * s.n * s.inner + i, st = s.inner;
      T mx = -std::numeric_limits<T>::infinity();
      for (int64_t j = 0; j < s.n; ++j) mx = std::max(mx, px[base + j * st]);
      T sum = 0;
      for (int64_t j = 0; j < s.n; ++j) sum += std::exp(px[base + j * st] - mx);
      if (log) {
        const T lse = mx + std::log(sum);
        for (int64_t j = 0; j < s.n; ++j) py[base + j * st] = px[base + j * st] - lse;
      } else {
        const T inv = T(1) / sum;
        for (int64_t j = 0; j < s.n; ++j) py[base + j * st] = std::exp(px[base + j * st] - mx) * inv;
      }
    }
  });
  return y;
}

}  // namespace

template <typename T>
VarT<T> Sum(const VarT<T>& x, std::vector<int> axes, bool keepdim) {
  G2P_CHECK(!axes.empty(), "Sum over no axes: use Sum(x) for all");
  return SumImpl(Op::kSum, x, std::move(axes), keepdim, 1.0);
}
template <typename T>
VarT<T> Sum(const VarT<T>& x) {
  return SumImpl(Op::kSum, x, {}, false, 1.0);
}
template <typename T>
VarT<T> Mean(const VarT<T>& x, std::vector<int> axes, bool keepdim) {
  G2P_CHECK(!axes.empty(), "Mean over no axes: use Mean(x) for all");
  const ReducedShapes r = Reduced(x.shape(), axes, keepdim);
  return SumImpl(Op::kMean, x, std::move(axes), keepdim, 1.0 / static_cast<double>(r.count));
}
template <typename T>
VarT<T> Mean(const VarT<T>& x) {
  return SumImpl(Op::kMean, x, {}, false, 1.0 / static_cast<double>(std::max<int64_t>(1, x.value().numel())));
}

template <typename T>
VarT<T> Max(const VarT<T>& x, int axis, bool keepdim) {
  const AxisSplit s = SplitAt(x.shape(), axis);
  const ReducedShapes r = Reduced(x.shape(), {axis}, keepdim);
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty(r.out);
  std::vector<int64_t> arg(s.outer * s.inner);
  for (int64_t row = 0; row < s.outer * s.inner; ++row) {
    const int64_t base = (row / s.inner) * s.n * s.inner + row % s.inner;
    int64_t best = 0;
    for (int64_t j = 1; j < s.n; ++j)
      if (xv.data()[base + j * s.inner] > xv.data()[base + best * s.inner]) best = j;
    arg[row] = base + best * s.inner;
    y.data()[row] = xv.data()[arg[row]];
  }
  return MakeVar<T>(Op::kMax, y, {x}, [arg, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dx = TensorT<T>::Zeros(xs);
    for (size_t row = 0; row < arg.size(); ++row) dx.data()[arg[row]] += g.data()[row];
    out.Take(0, std::move(dx));
  });
}

template <typename T>
VarT<T> Softmax(const VarT<T>& x, int axis) {
  const AxisSplit s = SplitAt(x.shape(), axis);
  const TensorT<T> y = SoftmaxForward(x.value().Contiguous(), s, false);
  return MakeVar<T>(Op::kSoftmax, y, {x}, [y, s](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    // dx = y ⊙ (g − Σ g⊙y)
    TensorT<T> dx = TensorT<T>::Empty(y.shape());
    ParallelFor(s.outer * s.inner, std::max<int64_t>(1, 4096 / s.n), [&](int64_t lo, int64_t hi) {
      for (int64_t row = lo; row < hi; ++row) {
        const int64_t base = (row / s.inner) * s.n * s.inner + row % s.inner, st = s.inner;
        T dot = 0;
        for (int64_t j = 0; j < s.n; ++j) dot += g.data()[base + j * st] * y.data()[base + j * st];
        for (int64_t j = 0; j < s.n; ++j)
          dx.data()[base + j * st] = y.data()[base + j * st] * (g.data()[base + j * st] - dot);
      }
    });
    out.Take(0, std::move(dx));
  });
}

template <typename T>
VarT<T> LogSoftmax(const VarT<T>& x, int axis) {
  const AxisSplit s = SplitAt(x.shape(), axis);
  const TensorT<T> y = SoftmaxForward(x.value().Contiguous(), s, true);
  return MakeVar<T>(Op::kLogSoftmax, y, {x}, [y, s](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    // dx = g − softmax ⊙ Σ g
    TensorT<T> dx = TensorT<T>::Empty(y.shape());
    ParallelFor(s.outer * s.inner, std::max<int64_t>(1, 4096 / s.n), [&](int64_t lo, int64_t hi) {
      for (int64_t row = lo; row < hi; ++row) {
        const int64_t base = (row / s.inner) * s.n * s.inner + row % s.inner, st = s.inner;
        T sum = 0;
        for (int64_t j = 0; j < s.n; ++j) sum += g.data()[base + j * st];
        for (int64_t j = 0; j < s.n; ++j)
          dx.data()[base + j * st] = g.data()[base + j * st] - std::exp(y.data()[base + j * st]) * sum;
      }
    });
    out.Take(0, std::move(dx));
  });
}

#define G2P_INST(T)                                              \
  template VarT<T> Sum(const VarT<T>&, std::vector<int>, bool);  \
  template VarT<T> Sum(const VarT<T>&);                          \
  template VarT<T> Mean(const VarT<T>&, std::vector<int>, bool); \
  template VarT<T> Mean(const VarT<T>&);                         \
  template VarT<T> Max(const VarT<T>&, int, bool);               \
  template VarT<T> Softmax(const VarT<T>&, int);                 \
  template VarT<T> LogSoftmax(const VarT<T>&, int);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
