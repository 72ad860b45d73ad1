// Finite-difference gradient checking, public so users can check ops and modules of their own.
//
// The check contracts f's output with a fixed random cotangent r, L = Σ r ⊙ f(x), and compares
// ∂L/∂x from Backward() with central differences in float64, element by element.
#pragma once

#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "core/autodiff/var.h"

namespace g2p::testing {

struct GradCheckOptions {
  double eps = 1e-6;   // central-difference step
  double atol = 1e-7;  // |analytic − numeric| ≤ atol + rtol·|numeric|
  double rtol = 1e-5;
  uint64_t seed = 7;  // of the cotangent
};

struct GradCheckReport {
  bool ok = true;
  double max_abs_error = 0.0;
  std::string worst;  // "input i element j: analytic a, numeric n"
  std::set<Op> ops;   // every op recorded in f's graph
};

using GradCheckFn = std::function<Var64(const std::vector<Var64>&)>;

GradCheckReport GradCheck(const GradCheckFn& f, const std::vector<Tensor64>& inputs,
                          const GradCheckOptions& options = {});

}  // namespace g2p::testing
