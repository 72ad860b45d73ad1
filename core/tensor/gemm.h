// Row-major GEMM: C = alpha * op(A) * op(B) + beta * C: the packed AVX-512 kernel, small-product
// forms and Eigen, split across threads.
#pragma once

#include <cstdint>

namespace g2p {

// op(A) is M×K, op(B) is K×N, C is M×N; lda/ldb/ldc are row strides of the stored matrices.
template <typename T>
void Gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b,
          int64_t ldb, T beta, T* c, int64_t ldc);

// C = op(A)·op(B) + bias added to every row (n values; C's old contents are ignored): a linear
// layer. The packed kernel adds the bias as it stores each tile; other paths pre-fill C with it
// and accumulate (beta = 1), the same bits.
template <typename T>
void GemmBias(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const T* a, int64_t lda, const T* b,
              int64_t ldb, const T* bias, T* c, int64_t ldc);

// Single-threaded variant, for callers that already parallelise over an outer loop.
template <typename T>
void GemmSerial(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda,
                const T* b, int64_t ldb, T beta, T* c, int64_t ldc);

// Counts the multiply-adds (m·n·k each) of every GEMM the process runs, on any thread, while it is
// alive: the matmuls, linear layers and convolutions (as im2col products) of a training step,
// forward and backward, which is how `g2p bench learners` turns a step into a FLOP rate. One at
// a time; without one, each GEMM pays a relaxed load.
class GemmCount {
 public:
  GemmCount();
  ~GemmCount();
  GemmCount(const GemmCount&) = delete;
  GemmCount& operator=(const GemmCount&) = delete;
  int64_t multiply_adds() const;
};

}  // namespace g2p
