// Broadcasting strides and the gradient reduction back to a broadcast operand's shape.
#include "core/tensor/broadcast.h"

#include "core/util/check.h"

namespace g2p {

Shape BroadcastStrides(const Shape& in, const Shape& out) {
  G2P_CHECK(in.size() <= out.size(), ToString(in), ToString(out));
  const Shape strides = RowMajorStrides(in);
  Shape result(out.size(), 0);
  const size_t lead = out.size() - in.size();
  for (size_t i = 0; i < in.size(); ++i) {
    G2P_CHECK(in[i] == out[lead + i] || in[i] == 1, ToString(in), ToString(out));
    result[lead + i] = in[i] == 1 ? 0 : strides[i];
  }
  return result;
}

template <typename T>
TensorT<T> SumToShape(const TensorT<T>& g, const Shape& shape) {
  if (g.shape() == shape) return g;
  const TensorT<T> gc = g.Contiguous();
  TensorT<T> out = TensorT<T>::Zeros(shape);
  const Shape& sg = gc.shape();
  if (sg.empty()) {
    out.data()[0] = gc.data()[0];
    return out;
  }
  const Shape so = BroadcastStrides(shape, sg);
  const int64_t inner = sg.back(), rows = gc.numel() / std::max<int64_t>(inner, 1);
  const int64_t io = so.back();
  const T* pg = gc.data();
  T* po = out.data();
  // Serial on purpose: rows of g may land on the same output element.
  for (int64_t r = 0; r < rows; ++r) {
    T* ro = po + detail::RowOffset(r, sg, so);
    const T* rg = pg + r * inner;
    if (io == 0) {
      T acc = 0;
      for (int64_t j = 0; j < inner; ++j) acc += rg[j];
      ro[0] += acc;
    } else {
      for (int64_t j = 0; j < inner; ++j) ro[j * io] += rg[j];
    }
  }
  return out;
}

template <typename T>
TensorT<T> ExpandTo(const TensorT<T>& t, const Shape& shape) {
  const TensorT<T> tc = t.Contiguous();
  if (tc.shape() == shape) return tc;
  TensorT<T> out = TensorT<T>::Empty(shape);
  if (shape.empty()) {
    out.data()[0] = tc.data()[0];
    return out;
  }
  const Shape st = BroadcastStrides(tc.shape(), shape);
  const int64_t inner = shape.back(), rows = out.numel() / std::max<int64_t>(inner, 1), it = st.back();
  const T* pt = tc.data();
  T* po = out.data();
  ParallelFor(rows, std::max<int64_t>(1, (1 << 16) / std::max<int64_t>(inner, 1)), [&](int64_t lo, int64_t hi) {
    for (int64_t r = lo; r < hi; ++r) {
      const T* rt = pt + detail::RowOffset(r, shape, st);
      for (int64_t j = 0; j < inner; ++j) po[r * inner + j] = rt[j * it];
    }
  });
  return out;
}

template Tensor ExpandTo(const Tensor&, const Shape&);
template Tensor64 ExpandTo(const Tensor64&, const Shape&);
template Tensor SumToShape(const Tensor&, const Shape&);
template Tensor64 SumToShape(const Tensor64&, const Shape&);

}  // namespace g2p
