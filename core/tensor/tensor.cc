// TensorT<T>: storage, views and small helpers.
#include "core/tensor/tensor.h"

#include "core/tensor/allocator.h"

#include <algorithm>
#include <cstring>

#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
std::shared_ptr<T[]> Allocate(int64_t n) {
  // 64-byte alignment: full AVX-512 lines for the kernels; large buffers are recycled.
  const size_t bytes = static_cast<size_t>(std::max<int64_t>(n, 1)) * sizeof(T);
  return std::shared_ptr<T[]>(static_cast<T*>(AllocateBuffer(bytes)), [bytes](T* q) { FreeBuffer(q, bytes); });
}

// Walks two same-shaped strided tensors row by row (a row = the last axis), calling
// f(offset_a, offset_b, length, inner_stride_a, inner_stride_b) once per row, rows in order.
template <typename F>
void ForEachRow(const Shape& shape, const Shape& sa, const Shape& sb, F&& f) {
  const int rank = static_cast<int>(shape.size());
  if (rank == 0) return f(0, 0, 1, 1, 1);
  const int64_t len = shape.back();
  if (len == 0) return;
  const int64_t rows = NumElements(shape) / len;
  std::vector<int64_t> idx(rank, 0);
  int64_t oa = 0, ob = 0;
  for (int64_t r = 0; r < rows; ++r) {
    f(oa, ob, len, sa.back(), sb.back());
    for (int d = rank - 2; d >= 0; --d) {
      if (++idx[d] < shape[d]) {
        oa += sa[d];
        ob += sb[d];
        break;
      }
      oa -= sa[d] * (shape[d] - 1);
      ob -= sb[d] * (shape[d] - 1);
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
  out.CopyFrom(*this);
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
  // Element-wise, so any split across threads gives the same bits (gradients of activations that
  // feed several ops are summed here: MBs on the backward pass's one thread otherwise).
  ParallelFor(numel(), 1 << 15, [&](int64_t lo, int64_t hi) {
    if (scale == T(1)) {
      for (int64_t i = lo; i < hi; ++i) d[i] += s[i];
    } else {
      for (int64_t i = lo; i < hi; ++i) d[i] += scale * s[i];
    }
  });
}

template <typename T>
void TensorT<T>::CopyFrom(const TensorT& other) {
  G2P_CHECK(shape_ == other.shape_, ToString(shape_), ToString(other.shape_));
  if (is_contiguous() && other.is_contiguous()) {
    std::memcpy(data(), other.data(), numel() * sizeof(T));
    return;
  }
  T* dst = data();
  const T* src = other.data();
  ForEachRow(shape_, strides_, other.strides_, [&](int64_t od, int64_t os, int64_t n, int64_t sd, int64_t ss) {
    if (sd == 1 && ss == 1) {
      std::memcpy(dst + od, src + os, n * sizeof(T));
    } else {
      for (int64_t j = 0; j < n; ++j) dst[od + j * sd] = src[os + j * ss];
    }
  });
}

template <typename T>
void TensorT<T>::AddFrom(const TensorT& other) {
  G2P_CHECK(shape_ == other.shape_, ToString(shape_), ToString(other.shape_));
  T* dst = data();
  const T* src = other.data();
  ForEachRow(shape_, strides_, other.strides_, [&](int64_t od, int64_t os, int64_t n, int64_t sd, int64_t ss) {
    if (sd == 1 && ss == 1) {
      for (int64_t j = 0; j < n; ++j) dst[od + j] += src[os + j];
    } else {
      for (int64_t j = 0; j < n; ++j) dst[od + j * sd] += src[os + j * ss];
    }
  });
}

template class TensorT<float>;
template class TensorT<double>;

Tensor GatherRows(const Tensor& x, const std::vector<int64_t>& rows) {
  const Tensor src = x.Contiguous();
  const int64_t per = src.numel() / src.size(0);
  Shape shape = src.shape();
  shape[0] = static_cast<int64_t>(rows.size());
  Tensor out = Tensor::Empty(shape);
  for (size_t i = 0; i < rows.size(); ++i) {
    G2P_CHECK(rows[i] >= 0 && rows[i] < src.size(0), rows[i], src.size(0));
    std::copy(src.data() + rows[i] * per, src.data() + (rows[i] + 1) * per, out.data() + i * per);
  }
  return out;
}
template TensorT<double> TensorT<float>::Cast<double>() const;
template TensorT<float> TensorT<double>::Cast<float>() const;
template TensorT<float> TensorT<float>::Cast<float>() const;
template TensorT<double> TensorT<double>::Cast<double>() const;

}  // namespace g2p
