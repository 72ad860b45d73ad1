// Throughput measurement for `g2p bench`: warm up, then time whole steps for a minimum
// duration, and report items per second.
#pragma once

#include <cstdint>
#include <functional>

namespace g2p::bench {

struct MeasureOptions {
  int warmup_steps = 2;
  int min_steps = 3;
  double min_seconds = 3.0;
};

// Items per second of step(), which processes items_per_step items each call.
double ItemsPerSecond(const std::function<void()>& step, double items_per_step, const MeasureOptions& o = {});

}  // namespace g2p::bench
