// What the parity programs share: the output against PyTorch's stored one, as the maximum
// absolute difference over the largest expected magnitude.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "core/tensor/tensor.h"

namespace g2p::testing {

// Prints "WHAT max relative error E over N tensors"; exit code 0 when below 1e-4, 1 otherwise.
inline int CompareWithPytorch(const Tensor& out, const Tensor& expected, const std::string& what, size_t tensors) {
  if (out.shape() != expected.shape()) {
    std::cerr << "shape " << ToString(out.shape()) << " vs PyTorch's " << ToString(expected.shape()) << "\n";
    return 1;
  }
  double err = 0, scale = 1e-12;
  for (int64_t i = 0; i < out.numel(); ++i) {
    err = std::max(err, static_cast<double>(std::abs(out.data()[i] - expected.data()[i])));
    scale = std::max(scale, static_cast<double>(std::abs(expected.data()[i])));
  }
  std::printf("%s max relative error %.2e over %zu tensors\n", what.c_str(), err / scale, tensors);
  return err / scale < 1e-4 ? 0 : 1;
}

}  // namespace g2p::testing
