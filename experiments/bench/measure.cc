// Throughput measurement: warm-up then timed steps.
#include "experiments/bench/measure.h"

#include <chrono>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "core/tensor/gemm.h"

namespace g2p::bench {

double ItemsPerSecond(const std::function<void()>& step, double items_per_step, const MeasureOptions& o) {
  for (int i = 0; i < o.warmup_steps; ++i) step();
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  int steps = 0;
  double elapsed = 0.0;
  while (steps < o.min_steps || elapsed < o.min_seconds) {
    step();
    ++steps;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return items_per_step * steps / elapsed;
}

StepRate MeasureStep(const std::function<void()>& step, double items_per_step, const MeasureOptions& o) {
  StepRate r;
  r.items_per_second = ItemsPerSecond(step, items_per_step, o);
  const GemmCount count;
  step();
  r.gflops = 2.0 * static_cast<double>(count.multiply_adds()) / items_per_step * r.items_per_second / 1e9;
  return r;
}

double GemmGflops(const MeasureOptions& o) {
  Rng rng(4);
  Tensor a_value = Tensor::Empty({1024, 1024}), b_value = Tensor::Empty({1024, 1024});
  rng.FillNormal(a_value, 0.0, 1.0);
  rng.FillNormal(b_value, 0.0, 1.0);
  const Var a = Constant(a_value), b = Constant(b_value);
  const double flops = 2.0 * 1024 * 1024 * 1024;
  return ItemsPerSecond(
             [&] {
               NoGradGuard no_grad;
               MatMul(a, b);
             },
             flops, o) /
         1e9;
}

}  // namespace g2p::bench
