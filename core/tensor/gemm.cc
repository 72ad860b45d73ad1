// Row-major GEMM: float32 on the packed AVX-512 kernel where it pays (sgemm_packed.cc), else on
// Eigen. Eigen runs single-threaded here (no OpenMP); large Eigen products are split into row
// blocks of C that TBB runs in parallel.
#include "core/tensor/gemm.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/parallel/parallel.h"
#include "core/tensor/sgemm_packed.h"

namespace g2p {
namespace {

template <typename T>
using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using ConstMap = Eigen::Map<const RowMat<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using MutMap = Eigen::Map<RowMat<T>, 0, Eigen::OuterStride<>>;

// C = αA·B + βC for a narrow B (n ≤ 16 columns, neither operand transposed): a convolution over
// a few time steps at batch 1. Eigen would pack A — the weights, the big operand — on every call
// and spend more time packing than multiplying. Here each C[i, j] is a dot product of A's row i
// with B's column j (copied out once, contiguous), summed in 16 independent lanes so the loop
// vectorises, with the N columns interleaved so N accumulator chains hide the FMA latency.
template <typename T, int N>
void NarrowRows(int64_t r0, int64_t r1, int64_t k, T alpha, const T* a, int64_t lda, const T* b, int64_t ldb, T beta,
                T* c, int64_t ldc) {
  constexpr int kLanes = 16;
  std::vector<T> bt(static_cast<size_t>(N) * k);  // Bᵀ: column j contiguous
  for (int64_t p = 0; p < k; ++p)
    for (int j = 0; j < N; ++j) bt[j * k + p] = b[p * ldb + j];
  const int64_t body = k / kLanes * kLanes;
  for (int64_t i = r0; i < r1; ++i) {
    const T* ai = a + i * lda;
    T acc[N][kLanes] = {};
    for (int64_t p = 0; p < body; p += kLanes)
      for (int j = 0; j < N; ++j) {
        const T* bj = bt.data() + j * k + p;
        for (int l = 0; l < kLanes; ++l) acc[j][l] += ai[p + l] * bj[l];
      }
    T* ci = c + i * ldc;
    for (int j = 0; j < N; ++j) {
      T sum = 0;
      for (int l = 0; l < kLanes; ++l) sum += acc[j][l];
      for (int64_t p = body; p < k; ++p) sum += ai[p] * bt[j * k + p];
      ci[j] = alpha * sum + (beta == T(0) ? T(0) : beta * ci[j]);
    }
  }
}

constexpr int64_t kNarrow = 16;

template <typename T, size_t... W>
constexpr auto NarrowTable(std::index_sequence<W...>) {
  return std::array{&NarrowRows<T, static_cast<int>(W) + 1>...};
}

// C rows [r0, r1) of the product.
template <typename T>
void GemmRows(bool ta, bool tb, int64_t r0, int64_t r1, int64_t n, int64_t k, T alpha, const T* a, int64_t lda,
              const T* b, int64_t ldb, T beta, T* c, int64_t ldc) {
  if (!ta && !tb && n <= kNarrow) {
    static constexpr auto table = NarrowTable<T>(std::make_index_sequence<kNarrow>());
    return table[n - 1](r0, r1, k, alpha, a, lda, b, ldb, beta, c, ldc);
  }
  const int64_t m = r1 - r0;
  MutMap<T> C(c + r0 * ldc, m, n, Eigen::OuterStride<>(ldc));
  if (beta == T(0)) {
    C.setZero();
  } else if (beta != T(1)) {
    C *= beta;
  }
  auto run = [&](const auto& A) {
    if (tb) {
      ConstMap<T> B(b, n, k, Eigen::OuterStride<>(ldb));
      C.noalias() += alpha * (A * B.transpose());
    } else {
      ConstMap<T> B(b, k, n, Eigen::OuterStride<>(ldb));
      C.noalias() += alpha * (A * B);
    }
  };
  if (ta) {
    ConstMap<T> A(a + r0, k, m, Eigen::OuterStride<>(lda));  // stored K×M, columns r0..r1
    run(A.transpose());
  } else {
    ConstMap<T> A(a + r0 * lda, m, k, Eigen::OuterStride<>(lda));
    run(A);
  }
}

// The packed kernel pays for its packing above a few hundred thousand multiply-adds; tiny
// products (attention tiles of one head, say) stay on Eigen.
template <typename T>
bool UsePacked(int64_t m, int64_t n, int64_t k) {
  if constexpr (std::is_same_v<T, float>) {
    return detail::PackedSgemmAvailable() && m >= 12 && n >= 32 && k >= 32 && m * n * k >= (1 << 18);
  }
  return false;
}

}  // namespace

template <typename T>
void GemmSerial(bool ta, bool tb, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b,
                int64_t ldb, T beta, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  if constexpr (std::is_same_v<T, float>) {
    if (UsePacked<T>(m, n, k)) return detail::PackedSgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, false);
  }
  GemmRows(ta, tb, 0, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

template <typename T>
void Gemm(bool ta, bool tb, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b, int64_t ldb,
          T beta, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  const double flops = 2.0 * m * n * k;
  const int threads = MaxThreads();
  if constexpr (std::is_same_v<T, float>) {
    if (UsePacked<T>(m, n, k))
      return detail::PackedSgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, threads > 1 && flops >= 4e6);
  }
  if (threads == 1 || flops < 4e6 || m < 32) {
    GemmRows(ta, tb, 0, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    return;
  }
  // Row blocks of a size that depends on m only, so results do not depend on --threads.
  const int64_t rows = m < 512 ? 32 : 128;
  ParallelFor(m, rows,
              [&](int64_t r0, int64_t r1) { GemmRows(ta, tb, r0, r1, n, k, alpha, a, lda, b, ldb, beta, c, ldc); });
}

template void Gemm<float>(bool, bool, int64_t, int64_t, int64_t, float, const float*, int64_t, const float*, int64_t,
                          float, float*, int64_t);
template void Gemm<double>(bool, bool, int64_t, int64_t, int64_t, double, const double*, int64_t, const double*,
                           int64_t, double, double*, int64_t);
template void GemmSerial<float>(bool, bool, int64_t, int64_t, int64_t, float, const float*, int64_t, const float*,
                                int64_t, float, float*, int64_t);
template void GemmSerial<double>(bool, bool, int64_t, int64_t, int64_t, double, const double*, int64_t, const double*,
                                 int64_t, double, double*, int64_t);

}  // namespace g2p
