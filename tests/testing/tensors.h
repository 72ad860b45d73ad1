// Helpers shared by the test suites: random tensors and element-wise comparison.
#pragma once

#include <gtest/gtest.h>

#include <cmath>

#include "core/random/rng.h"
#include "core/tensor/tensor.h"

namespace g2p::testing {

template <typename T = float>
TensorT<T> RandomTensor(const Shape& shape, uint64_t seed, double lo = -1.0, double hi = 1.0) {
  TensorT<T> t = TensorT<T>::Empty(shape);
  Rng rng(seed);
  rng.FillUniform(t, lo, hi);
  return t;
}

template <typename T>
::testing::AssertionResult AllClose(const TensorT<T>& a, const TensorT<T>& b, double tol) {
  if (a.shape() != b.shape())
    return ::testing::AssertionFailure() << "shapes " << ToString(a.shape()) << " vs " << ToString(b.shape());
  const auto va = a.ToVector(), vb = b.ToVector();
  for (size_t i = 0; i < va.size(); ++i)
    if (!(std::abs(static_cast<double>(va[i]) - vb[i]) <= tol * (1.0 + std::abs(static_cast<double>(vb[i])))))
      return ::testing::AssertionFailure() << "element " << i << ": " << va[i] << " vs " << vb[i];
  return ::testing::AssertionSuccess();
}

}  // namespace g2p::testing
