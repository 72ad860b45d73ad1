// TensorT<T>: an N-d array on shared, 64-byte aligned storage with strided views.
//
// Copying a tensor shares its storage (like PyTorch); Clone() copies the data. Reshape of a
// contiguous tensor, Transpose, Permute and Slice are views. Kernels read data() and so expect
// contiguous tensors: call Contiguous() (a no-op when already contiguous) before handing a view
// to one. float is the working type; double exists for finite-difference gradient checks.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <vector>

#include "core/tensor/shape.h"

namespace g2p {

template <typename T>
class TensorT {
 public:
  using Scalar = T;

  TensorT() = default;  // an empty (undefined) tensor: defined() is false

  static TensorT Empty(const Shape& shape);  // uninitialised
  static TensorT Zeros(const Shape& shape);
  static TensorT Full(const Shape& shape, T value);
  static TensorT FromVector(const Shape& shape, const std::vector<T>& values);
  static TensorT Scalar0(T value) { return Full({}, value); }  // rank-0

  bool defined() const { return storage_ != nullptr; }
  const Shape& shape() const { return shape_; }
  const Shape& strides() const { return strides_; }
  int dim() const { return static_cast<int>(shape_.size()); }
  int64_t size(int axis) const;
  int64_t numel() const { return NumElements(shape_); }
  bool is_contiguous() const;

  T* data() { return storage_.get() + offset_; }
  const T* data() const { return storage_.get() + offset_; }
  T item() const;                                    // the single element of a 1-element tensor
  T at(std::initializer_list<int64_t> index) const;  // strided read, for tests and small code
  std::vector<T> ToVector() const;                   // row-major copy

  TensorT Contiguous() const;
  TensorT Clone() const;
  TensorT Reshape(Shape shape) const;  // one -1 allowed; a view when contiguous
  TensorT Transpose(int a, int b) const;
  TensorT Permute(const std::vector<int>& order) const;
  TensorT Slice(int axis, int64_t start, int64_t end, int64_t step = 1) const;
  template <typename U>
  TensorT<U> Cast() const;

  // In-place helpers for kernels and optimisers (Fill and AddInPlace need this contiguous).
  void Fill(T value);
  void AddInPlace(const TensorT& other, T scale = T(1));  // this += scale * other, same shape
  void CopyFrom(const TensorT& other);  // same shape; either may be a view (writes through)
  void AddFrom(const TensorT& other);   // this += other, same shape; either may be a view

 private:
  std::shared_ptr<T[]> storage_;
  Shape shape_;
  Shape strides_;
  int64_t offset_ = 0;
};

using Tensor = TensorT<float>;
using Tensor64 = TensorT<double>;

extern template class TensorT<float>;
extern template class TensorT<double>;

// Rows `rows` of x along its first axis, copied into a new contiguous [rows.size(), …] tensor
// (a training batch from a cache of samples).
Tensor GatherRows(const Tensor& x, const std::vector<int64_t>& rows);

}  // namespace g2p
