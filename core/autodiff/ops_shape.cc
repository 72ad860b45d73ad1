// Shape ops: reshape/permute/slice views, concat and stack, and indexing (index-select,
// gather, embedding). Views share storage forward; their gradients are copied, never aliased.
#include <algorithm>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// Concatenates contiguous tensors along `ax` (all other axes equal).
template <typename T>
TensorT<T> ConcatTensors(const std::vector<TensorT<T>>& parts, int ax) {
  Shape shape = parts[0].shape();
  shape[ax] = 0;
  for (const auto& p : parts) {
    G2P_CHECK(p.dim() == static_cast<int>(shape.size()), ToString(p.shape()), ToString(parts[0].shape()));
    for (int d = 0; d < p.dim(); ++d)
      G2P_CHECK(d == ax || p.size(d) == parts[0].size(d), ToString(p.shape()), ToString(parts[0].shape()), ax);
    shape[ax] += p.size(ax);
  }
  TensorT<T> out = TensorT<T>::Empty(shape);
  const AxisSplit s = SplitAt(shape, ax);
  int64_t at = 0;
  for (const auto& p : parts) {
    const TensorT<T> pc = p.Contiguous();
    const int64_t run = p.size(ax) * s.inner;
    for (int64_t o = 0; o < s.outer; ++o)
      std::copy(pc.data() + o * run, pc.data() + (o + 1) * run, out.data() + o * s.n * s.inner + at);
    at += run;
  }
  return out;
}

// The gradient of each concatenated part: its slice of g along `ax`.
template <typename T>
void SplitGrad(const TensorT<T>& g, int ax, const std::vector<Shape>& shapes, GradSink<T>& out, bool squeeze) {
  int64_t at = 0;
  for (size_t i = 0; i < shapes.size(); ++i) {
    const int64_t len = squeeze ? 1 : shapes[i][ax];
    if (out.needs(static_cast<int>(i))) {
      TensorT<T> part = g.Slice(ax, at, at + len).Contiguous();
      if (part.data() == g.data()) part = part.Clone();
      out.Take(static_cast<int>(i), part.Reshape(shapes[i]));
    }
    at += len;
  }
}

}  // namespace

template <typename T>
VarT<T> Reshape(const VarT<T>& x, const Shape& shape) {
  return MakeVar<T>(
      Op::kReshape, x.value().Reshape(shape), {x},
      [xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) { out.Add(0, g.Reshape(xs)); });
}

template <typename T>
VarT<T> Permute(const VarT<T>& x, const std::vector<int>& order) {
  std::vector<int> inverse(order.size());
  for (size_t i = 0; i < order.size(); ++i) inverse[NormalizeAxis(order[i], x.dim())] = static_cast<int>(i);
  return MakeVar<T>(Op::kPermute, x.value().Permute(order), {x},
                    [inverse](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      const TensorT<T> p = g.Permute(inverse);
                      out.Take(0, p.is_contiguous() ? p.Clone() : p.Contiguous());  // never alias g
                    });
}

template <typename T>
VarT<T> Transpose(const VarT<T>& x, int a, int b) {
  std::vector<int> order(x.dim());
  for (int i = 0; i < x.dim(); ++i) order[i] = i;
  std::swap(order[NormalizeAxis(a, x.dim())], order[NormalizeAxis(b, x.dim())]);
  return Permute(x, order);
}

template <typename T>
VarT<T> Slice(const VarT<T>& x, int axis, int64_t start, int64_t end, int64_t step) {
  return MakeVar<T>(
      Op::kSlice, x.value().Slice(axis, start, end, step), {x},
      [=](const TensorT<T>& g, const In<T>&, GradSink<T>& out) { out.AddToSlice(0, axis, start, end, step, g); });
}

template <typename T>
VarT<T> Concat(const std::vector<VarT<T>>& xs, int axis) {
  G2P_CHECK(!xs.empty());
  const int ax = NormalizeAxis(axis, xs[0].dim());
  std::vector<TensorT<T>> parts;
  std::vector<Shape> shapes;
  for (const auto& x : xs) {
    parts.push_back(x.value());
    shapes.push_back(x.shape());
  }
  return MakeVar<T>(
      Op::kConcat, ConcatTensors(parts, ax), xs,
      [ax, shapes](const TensorT<T>& g, const In<T>&, GradSink<T>& out) { SplitGrad(g, ax, shapes, out, false); });
}

template <typename T>
VarT<T> Stack(const std::vector<VarT<T>>& xs, int axis) {
  G2P_CHECK(!xs.empty());
  const int ax = NormalizeAxis(axis, xs[0].dim() + 1);
  std::vector<TensorT<T>> parts;
  std::vector<Shape> shapes;
  for (const auto& x : xs) {
    G2P_CHECK(x.shape() == xs[0].shape(), ToString(x.shape()), ToString(xs[0].shape()));
    Shape s = x.shape();
    s.insert(s.begin() + ax, 1);
    parts.push_back(x.value().Reshape(s));
    shapes.push_back(x.shape());
  }
  return MakeVar<T>(
      Op::kStack, ConcatTensors(parts, ax), xs,
      [ax, shapes](const TensorT<T>& g, const In<T>&, GradSink<T>& out) { SplitGrad(g, ax, shapes, out, true); });
}

template <typename T>
VarT<T> IndexSelect(const VarT<T>& x, int axis, const std::vector<int64_t>& index) {
  const int ax = NormalizeAxis(axis, x.dim());
  const AxisSplit s = SplitAt(x.shape(), ax);
  for (int64_t i : index) G2P_CHECK(i >= 0 && i < s.n, i, s.n, axis);
  Shape shape = x.shape();
  shape[ax] = static_cast<int64_t>(index.size());
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty(shape);
  const int64_t m = shape[ax];
  for (int64_t o = 0; o < s.outer; ++o)
    for (int64_t j = 0; j < m; ++j)
      std::copy_n(xv.data() + (o * s.n + index[j]) * s.inner, s.inner, y.data() + (o * m + j) * s.inner);
  return MakeVar<T>(Op::kIndexSelect, y, {x},
                    [s, m, index, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> dx = TensorT<T>::Zeros(xs);
                      for (int64_t o = 0; o < s.outer; ++o)
                        for (int64_t j = 0; j < m; ++j)
                          for (int64_t k = 0; k < s.inner; ++k)
                            dx.data()[(o * s.n + index[j]) * s.inner + k] += g.data()[(o * m + j) * s.inner + k];
                      out.Take(0, std::move(dx));
                    });
}

template <typename T>
VarT<T> Gather(const VarT<T>& x, int axis, const std::vector<int64_t>& index, const Shape& index_shape) {
  const int ax = NormalizeAxis(axis, x.dim());
  G2P_CHECK(
      static_cast<int>(index_shape.size()) == x.dim() && static_cast<int64_t>(index.size()) == NumElements(index_shape),
      ToString(index_shape), ToString(x.shape()), index.size());
  for (int d = 0; d < x.dim(); ++d)
    G2P_CHECK(d == ax || index_shape[d] <= x.size(d), ToString(index_shape), ToString(x.shape()));
  // Source offset of every output element: its own coordinates, the axis one replaced by index.
  const Shape xstr = RowMajorStrides(x.shape());
  std::vector<int64_t> src(index.size());
  std::vector<int64_t> coord(x.dim(), 0);
  for (size_t i = 0; i < index.size(); ++i) {
    G2P_CHECK(index[i] >= 0 && index[i] < x.size(ax), i, index[i], x.size(ax));
    int64_t off = 0;
    for (int d = 0; d < x.dim(); ++d) off += (d == ax ? index[i] : coord[d]) * xstr[d];
    src[i] = off;
    for (int d = x.dim() - 1; d >= 0 && ++coord[d] == index_shape[d]; --d) coord[d] = 0;
  }
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty(index_shape);
  for (size_t i = 0; i < src.size(); ++i) y.data()[i] = xv.data()[src[i]];
  return MakeVar<T>(Op::kGather, y, {x}, [src, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dx = TensorT<T>::Zeros(xs);
    for (size_t i = 0; i < src.size(); ++i) dx.data()[src[i]] += g.data()[i];
    out.Take(0, std::move(dx));
  });
}

template <typename T>
VarT<T> Embedding(const VarT<T>& weight, const std::vector<int64_t>& ids, const Shape& ids_shape) {
  G2P_CHECK(weight.dim() == 2 && static_cast<int64_t>(ids.size()) == NumElements(ids_shape), ToString(weight.shape()),
            ids.size(), ToString(ids_shape));
  const int64_t vocab = weight.size(0), d = weight.size(1);
  for (int64_t id : ids) G2P_CHECK(id >= 0 && id < vocab, id, vocab);
  Shape shape = ids_shape;
  shape.push_back(d);
  const TensorT<T> wv = weight.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty(shape);
  for (size_t i = 0; i < ids.size(); ++i) std::copy_n(wv.data() + ids[i] * d, d, y.data() + i * d);
  return MakeVar<T>(Op::kEmbedding, y, {weight},
                    [ids, d, ws = weight.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> dw = TensorT<T>::Zeros(ws);
                      for (size_t i = 0; i < ids.size(); ++i)
                        for (int64_t k = 0; k < d; ++k) dw.data()[ids[i] * d + k] += g.data()[i * d + k];
                      out.Take(0, std::move(dw));
                    });
}

#define G2P_INST(T)                                                                        \
  template VarT<T> Reshape(const VarT<T>&, const Shape&);                                  \
  template VarT<T> Permute(const VarT<T>&, const std::vector<int>&);                       \
  template VarT<T> Transpose(const VarT<T>&, int, int);                                    \
  template VarT<T> Slice(const VarT<T>&, int, int64_t, int64_t, int64_t);                  \
  template VarT<T> Concat(const std::vector<VarT<T>>&, int);                               \
  template VarT<T> Stack(const std::vector<VarT<T>>&, int);                                \
  template VarT<T> IndexSelect(const VarT<T>&, int, const std::vector<int64_t>&);          \
  template VarT<T> Gather(const VarT<T>&, int, const std::vector<int64_t>&, const Shape&); \
  template VarT<T> Embedding(const VarT<T>&, const std::vector<int64_t>&, const Shape&);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
