// Google Benchmark micro-benchmarks of the core's hot kernels, for tuning one kernel at a time
// (the end-to-end workloads are `g2p bench core`). Run: build/g2p_kernels_bench [--benchmark_filter=RE]
#include <benchmark/benchmark.h>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "core/tensor/gemm.h"

namespace g2p {
namespace {

Tensor Random(const Shape& s, uint64_t seed) {
  Tensor t = Tensor::Empty(s);
  Rng(seed).FillUniform(t, -1, 1);
  return t;
}

// C[m,n] = A[m,k]·B[k,n], the shapes the affordance heads and the transformer run.
void BM_Gemm(benchmark::State& state) {
  const int64_t m = state.range(0), n = state.range(1), k = state.range(2);
  const Tensor a = Random({m, k}, 1), b = Random({k, n}, 2);
  Tensor c = Tensor::Empty({m, n});
  for (auto _ : state) {
    Gemm<float>(false, false, m, n, k, 1.0f, a.data(), k, b.data(), n, 0.0f, c.data(), n);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(2.0 * m * n * k, benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}
BENCHMARK(BM_Gemm)
    ->Args({1024, 1024, 1024})
    ->Args({128, 256, 3456})
    ->Args({2368, 768, 256})
    ->Args({2368, 256, 1024})
    ->Args({256, 4, 1280})  // Diffusion Policy's UNet at batch 1: Conv1d k=5 over 4, 8 and 16 steps
    ->Args({256, 8, 1280})
    ->Args({128, 16, 640})
    ->Args({48, 16, 48})  // ACT's attention at batch 1 per head: P·V, 48 tokens, head width 16
    ->UseRealTime();

// The contact head's first convolution, forward and backward (weights only: features are frozen).
void BM_Conv2dHeads(benchmark::State& state) {
  const Var x = Constant(Random({16, 384, 16, 16}, 3));
  Var w = Parameter(Random({128, 384, 3, 3}, 4)), b = Parameter(Random({128}, 5));
  for (auto _ : state) {
    w.ZeroGrad();
    b.ZeroGrad();
    Sum(Conv2d(x, w, b, {.pad_h = 1, .pad_w = 1})).Backward();
  }
  state.SetItemsProcessed(state.iterations() * 16);
}
BENCHMARK(BM_Conv2dHeads)->UseRealTime();

// Diffusion Policy's UNet convolution in training: Conv1d k = 5, "same" padding, over 16 steps of
// a batch of 64, forward and backward (input and weight gradients).
void BM_Conv1dUnet(benchmark::State& state) {
  const int64_t c = state.range(0), steps = state.range(1);
  Var x = Parameter(Random({64, c, steps}, 8)), w = Parameter(Random({c, c, 5}, 9)), b = Parameter(Random({c}, 10));
  for (auto _ : state) {
    x.ZeroGrad();
    w.ZeroGrad();
    b.ZeroGrad();
    Sum(Conv1d(x, w, b, 1, 2)).Backward();
  }
  state.SetItemsProcessed(state.iterations() * 64);
}
BENCHMARK(BM_Conv1dUnet)->Args({64, 16})->Args({128, 8})->Args({256, 4})->UseRealTime();

void BM_UpsampleBilinear2x(benchmark::State& state) {
  Var x = Parameter(Random({16, 128, 16, 16}, 6));
  for (auto _ : state) {
    x.ZeroGrad();
    Sum(UpsampleBilinear2x(x)).Backward();
  }
  state.SetItemsProcessed(state.iterations() * 16);
}
BENCHMARK(BM_UpsampleBilinear2x)->UseRealTime();

void BM_SelfAttention(benchmark::State& state) {
  Var qkv = Parameter(Random({32, 74, 768}, 7));
  for (auto _ : state) {
    qkv.ZeroGrad();
    Sum(Attention(Slice(qkv, 2, 0, 256), Slice(qkv, 2, 256, 512), Slice(qkv, 2, 512, 768), 8, Tensor())).Backward();
  }
  state.SetItemsProcessed(state.iterations() * 32);
}
BENCHMARK(BM_SelfAttention)->UseRealTime();

}  // namespace
}  // namespace g2p

BENCHMARK_MAIN();
