// Finite-difference gradient checking in float64.
#include "core/testing/gradcheck.h"

#include <cmath>
#include <sstream>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::testing {
namespace {

// L = Σ r ⊙ f(x) without building a graph.
double Contract(const GradCheckFn& f, const std::vector<Tensor64>& inputs, const Tensor64& r) {
  NoGradGuard guard;
  std::vector<Var64> leaves;
  for (const auto& t : inputs) leaves.emplace_back(t, false);
  const Tensor64 y = f(leaves).value().Contiguous();
  double sum = 0.0;
  for (int64_t i = 0; i < y.numel(); ++i) sum += y.data()[i] * r.data()[i];
  return sum;
}

}  // namespace

GradCheckReport GradCheck(const GradCheckFn& f, const std::vector<Tensor64>& inputs, const GradCheckOptions& options) {
  GradCheckReport report;
  std::vector<Var64> leaves;
  for (const auto& t : inputs) leaves.emplace_back(t.Clone(), true);
  const Var64 y = f(leaves);
  VisitGraph<double>(y, [&](const Var64& v) { report.ops.insert(v.op()); });
  Tensor64 r = Tensor64::Empty(y.shape());
  Rng rng(options.seed);
  rng.FillNormal(r, 0.0, 1.0);
  Sum(Mul(y, Constant(r))).Backward();

  for (size_t i = 0; i < inputs.size(); ++i) {
    std::vector<Tensor64> probe;
    for (const auto& t : inputs) probe.push_back(t.Clone());
    const Tensor64& grad = leaves[i].grad();
    for (int64_t j = 0; j < probe[i].numel(); ++j) {
      double& x = probe[i].data()[j];
      const double x0 = x;
      x = x0 + options.eps;
      const double up = Contract(f, probe, r);
      x = x0 - options.eps;
      const double down = Contract(f, probe, r);
      x = x0;
      const double numeric = (up - down) / (2.0 * options.eps);
      const double analytic = grad.defined() ? grad.data()[j] : 0.0;
      const double err = std::abs(analytic - numeric);
      if (err > report.max_abs_error) {
        report.max_abs_error = err;
        std::ostringstream os;
        os << "input " << i << " element " << j << ": analytic " << analytic << ", numeric " << numeric;
        report.worst = os.str();
      }
      if (err > options.atol + options.rtol * std::abs(numeric)) report.ok = false;
    }
  }
  return report;
}

}  // namespace g2p::testing
