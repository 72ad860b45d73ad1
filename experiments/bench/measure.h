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

// A training step's speed and the FLOP rate of its GEMMs: items per second as ItemsPerSecond
// measures them, and the floating-point operations (2 per multiply-add, GemmCount) of every
// matmul, linear layer and convolution of one more step, forward and backward, at that speed.
struct StepRate {
  double items_per_second = 0, gflops = 0;
};
StepRate MeasureStep(const std::function<void()>& step, double items_per_step, const MeasureOptions& o = {});

// GFLOP/s of a 1024³ float GEMM (no gradient) at the process's thread bound.
double GemmGflops(const MeasureOptions& o = {});

}  // namespace g2p::bench
