// Broadcasting kernels: elementwise binary ops over NumPy-broadcast shapes, and the reduction
// that sends a gradient back to the shape of a broadcast operand.
#pragma once

#include <algorithm>
#include <vector>

#include "core/parallel/parallel.h"
#include "core/tensor/tensor.h"

namespace g2p {

// Strides of a contiguous tensor of shape `in` seen in the rank of `out`, 0 on broadcast axes.
Shape BroadcastStrides(const Shape& in, const Shape& out);

namespace detail {
// Offset of the first element of row `row` (all axes but the last) for the given strides.
inline int64_t RowOffset(int64_t row, const Shape& shape, const Shape& strides) {
  int64_t off = 0;
  for (int d = static_cast<int>(shape.size()) - 2; d >= 0; --d) {
    off += (row % shape[d]) * strides[d];
    row /= shape[d];
  }
  return off;
}
}  // namespace detail

// out[i] = f(a[i'], b[i'']) with a, b broadcast to out's shape. a, b contiguous; out allocated.
template <typename T, typename F>
void BinaryBroadcast(const TensorT<T>& a, const TensorT<T>& b, TensorT<T>& out, F f) {
  const T* pa = a.data();
  const T* pb = b.data();
  T* po = out.data();
  const int64_t n = out.numel();
  if (a.shape() == b.shape()) {
    ParallelFor(n, 1 << 16, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i) po[i] = f(pa[i], pb[i]);
    });
    return;
  }
  const Shape& so = out.shape();
  if (so.empty()) {
    po[0] = f(pa[0], pb[0]);
    return;
  }
  const Shape sa = BroadcastStrides(a.shape(), so), sb = BroadcastStrides(b.shape(), so);
  const int64_t inner = so.back(), rows = n / std::max<int64_t>(inner, 1);
  const int64_t ia = sa.back(), ib = sb.back();
  ParallelFor(rows, std::max<int64_t>(1, (1 << 16) / std::max<int64_t>(inner, 1)), [&](int64_t lo, int64_t hi) {
    for (int64_t r = lo; r < hi; ++r) {
      const T* ra = pa + detail::RowOffset(r, so, sa);
      const T* rb = pb + detail::RowOffset(r, so, sb);
      T* ro = po + r * inner;
      for (int64_t j = 0; j < inner; ++j) ro[j] = f(ra[j * ia], rb[j * ib]);
    }
  });
}

// t broadcast to `shape` (a new contiguous tensor).
template <typename T>
TensorT<T> ExpandTo(const TensorT<T>& t, const Shape& shape);

// Sums g (of a broadcast result's shape) over the axes where `shape` was broadcast.
template <typename T>
TensorT<T> SumToShape(const TensorT<T>& g, const Shape& shape);

}  // namespace g2p
