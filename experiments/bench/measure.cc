// Throughput measurement: warm-up then timed steps.
#include "experiments/bench/measure.h"

#include <chrono>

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

}  // namespace g2p::bench
