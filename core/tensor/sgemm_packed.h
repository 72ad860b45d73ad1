// A packed float32 GEMM for AVX-512 (BLIS-style: packed panels, a 12×32 register tile), used
// by Gemm<float> for all but tiny products where it measures faster than Eigen's kernel.
#pragma once

#include <cstdint>

namespace g2p::detail {

// True when this build has the AVX-512 kernel (compiled with -march supporting AVX-512F).
bool PackedSgemmAvailable();

// Row-major C = alpha·op(A)·op(B) + beta·C, as Gemm. parallel: split row blocks over threads.
// bias (n values, beta must be 0): C = alpha·op(A)·op(B) + bias added to every row, in the
// kernel's store, with the bits of C pre-filled with the bias and beta = 1.
void PackedSgemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a, int64_t lda,
                 const float* b, int64_t ldb, float beta, float* c, int64_t ldc, bool parallel,
                 const float* bias = nullptr);

}  // namespace g2p::detail
