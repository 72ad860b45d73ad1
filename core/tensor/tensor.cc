// TensorT<T>: storage, views and small helpers.
#include "core/tensor/tensor.h"

#include "core/tensor/allocator.h"

#include <algorithm>
#include <cstring>

#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
std::shared_ptr<T[]> Allocate(int64_t n) {
  // 64-byte alignment: full AVX-512 lines for the kernels; large buffers are recycled.
  const size_t bytes = static_cast<size_t>(std::max<int64_t>(n, 1)) * sizeof(T);
  return std::shared_ptr<T[]>(static_cast<T*>(AllocateBuffer(bytes)), [bytes](T* q) { FreeBuffer(q, bytes); });
}

// Visits every element index of a strided tensor in row-major order, calling f(linear, offset).
template <typename F>
void ForEachStrided(const Shape& shape, const Shape& strides, F&& f) {
  const int rank = static_cast<int>(shape.size());
  const int64_t n = NumElements(shape);
  std::vector<int64_t> idx(rank, 0);
  int64_t off = 0;
  for (int64_t i = 0; i < n; ++i) {
    f(i, off);
    for (int d = rank - 1; d >= 0; --d) {
      if (++idx[d] < shape[d]) {
        off += strides[d];
        break;
      }
      off -= strides[d] * (shape[d] - 1);
      idx[d] = 0;
    }
  }
}

}  // namespace

template <typename T>
TensorT<T> TensorT<T>::Empty(const Shape& shape) {
  for (int64_t d : shape) G2P_CHECK(d >= 0, ToString(shape));
  TensorT t;
  t.storage_ = Allocate<T>(NumElements(shape));
  t.shape_ = shape;
  t.strides_ = RowMajorStrides(shape);
  return t;
}

template <typename T>
TensorT<T> TensorT<T>::Zeros(const Shape& shape) {
  return Full(shape, T(0));
}

template <typename T>
TensorT<T> TensorT<T>::Full(const Shape& shape, T value) {
  TensorT t = Empty(shape);
  t.Fill(value);
  return t;
}

template <typename T>
TensorT<T> TensorT<T>::FromVector(const Shape& shape, const std::vector<T>& values) {
  G2P_CHECK(NumElements(shape) == static_cast<int64_t>(values.size()), ToString(shape), values.size());
  TensorT t = Empty(shape);
  std::copy(values.begin(), values.end(), t.data());
  return t;
}

template <typename T>
int64_t TensorT<T>::size(int axis) const {
  return shape_[NormalizeAxis(axis, dim())];
}

template <typename T>
bool TensorT<T>::is_contiguous() const {
  int64_t expected = 1;
  for (int d = dim() - 1; d >= 0; --d) {
    if (shape_[d] != 1 && strides_[d] != expected) return false;
    expected *= shape_[d];
  }
  return true;
}

template <typename T>
T TensorT<T>::item() const {
  G2P_CHECK(numel() == 1, ToString(shape_));
  return *data();
}

template <typename T>
T TensorT<T>::at(std::initializer_list<int64_t> index) const {
  G2P_CHECK(static_cast<int>(index.size()) == dim(), index.size(), ToString(shape_));
  int64_t off = 0;
  int d = 0;
  for (int64_t i : index) {
    G2P_CHECK(i >= 0 && i < shape_[d], d, i, ToString(shape_));
    off += i * strides_[d++];
  }
  return data()[off];
}

template <typename T>
std::vector<T> TensorT<T>::ToVector() const {
  TensorT c = Contiguous();
  return std::vector<T>(c.data(), c.data() + c.numel());
}

template <typename T>
TensorT<T> TensorT<T>::Contiguous() const {
  if (is_contiguous()) return *this;
  TensorT out = Empty(shape_);
  const T* src = data();
  T* dst = out.data();
  ForEachStrided(shape_, strides_, [&](int64_t i, int64_t off) { dst[i] = src[off]; });
  return out;
}

template <typename T>
TensorT<T> TensorT<T>::Clone() const {
  TensorT out = Empty(shape_);
  out.CopyFrom(*this);
  return out;
}

template <typename T>
TensorT<T> TensorT<T>::Reshape(Shape shape) const {
  int infer = -1;
  int64_t known = 1;
  for (int i = 0; i < static_cast<int>(shape.size()); ++i) {
    if (shape[i] == -1) {
      G2P_CHECK(infer < 0, ToString(shape));
      infer = i;
    } else {
      known *= shape[i];
    }
  }
  if (infer >= 0) {
    G2P_CHECK(known > 0 && numel() % known == 0, ToString(shape_), ToString(shape));
    shape[infer] = numel() / known;
  }
  G2P_CHECK(NumElements(shape) == numel(), ToString(shape_), ToString(shape));
  TensorT out = Contiguous();
  out.shape_ = shape;
  out.strides_ = RowMajorStrides(shape);
  return out;
}

template <typename T>
TensorT<T> TensorT<T>::Transpose(int a, int b) const {
  std::vector<int> order(dim());
  for (int i = 0; i < dim(); ++i) order[i] = i;
  std::swap(order[NormalizeAxis(a, dim())], order[NormalizeAxis(b, dim())]);
  return Permute(order);
}

template <typename T>
TensorT<T> TensorT<T>::Permute(const std::vector<int>& order) const {
  G2P_CHECK(static_cast<int>(order.size()) == dim(), order.size(), dim());
  TensorT out = *this;
  std::vector<bool> seen(dim(), false);
  for (int i = 0; i < dim(); ++i) {
    const int src = NormalizeAxis(order[i], dim());
    G2P_CHECK(!seen[src], order);
    seen[src] = true;
    out.shape_[i] = shape_[src];
    out.strides_[i] = strides_[src];
  }
  return out;
}

template <typename T>
TensorT<T> TensorT<T>::Slice(int axis, int64_t start, int64_t end, int64_t step) const {
  const int a = NormalizeAxis(axis, dim());
  const int64_t n = shape_[a];
  if (start < 0) start += n;
  if (end < 0) end += n;
  end = std::min(end, n);
  G2P_CHECK(step > 0 && start >= 0 && start <= end, axis, start, end, step, ToString(shape_));
  TensorT out = *this;
  out.offset_ += start * strides_[a];
  out.shape_[a] = (end - start + step - 1) / step;
  out.strides_[a] = strides_[a] * step;
  return out;
}

template <typename T>
template <typename U>
TensorT<U> TensorT<T>::Cast() const {
  TensorT c = Contiguous();
  TensorT<U> out = TensorT<U>::Empty(shape_);
  for (int64_t i = 0; i < c.numel(); ++i) out.data()[i] = static_cast<U>(c.data()[i]);
  return out;
}

template <typename T>
void TensorT<T>::Fill(T value) {
  G2P_CHECK(is_contiguous());
  std::fill(data(), data() + numel(), value);
}

template <typename T>
void TensorT<T>::AddInPlace(const TensorT& other, T scale) {
  G2P_CHECK(shape_ == other.shape_ && is_contiguous(), ToString(shape_), ToString(other.shape_));
  const TensorT o = other.Contiguous();
  T* d = data();
  const T* s = o.data();
  const int64_t n = numel();
  if (scale == T(1)) {
    for (int64_t i = 0; i < n; ++i) d[i] += s[i];
  } else {
    for (int64_t i = 0; i < n; ++i) d[i] += scale * s[i];
  }
}

template <typename T>
void TensorT<T>::CopyFrom(const TensorT& other) {
  G2P_CHECK(shape_ == other.shape_, ToString(shape_), ToString(other.shape_));
  if (is_contiguous() && other.is_contiguous()) {
    std::memcpy(data(), other.data(), numel() * sizeof(T));
    return;
  }
  // Strided destination (a view being written) or source: walk the source, map each element's
  // row-major index to the destination's offset.
  const TensorT src = other.Contiguous();
  const T* s = src.data();
  T* dst = data();
  ForEachStrided(shape_, strides_, [&](int64_t i, int64_t off) { dst[off] = s[i]; });
}

template class TensorT<float>;
template class TensorT<double>;
template TensorT<double> TensorT<float>::Cast<double>() const;
template TensorT<float> TensorT<double>::Cast<float>() const;
template TensorT<float> TensorT<float>::Cast<float>() const;
template TensorT<double> TensorT<double>::Cast<double>() const;

}  // namespace g2p
