// Row-major GEMM on Eigen. Eigen runs single-threaded here (no OpenMP); large products are split
// into row blocks of C that TBB runs in parallel, which measured ~1.7× on 2 cores for 1024³.
#include "core/tensor/gemm.h"

#include <Eigen/Core>
#include <algorithm>

#include "core/parallel/parallel.h"

namespace g2p {
namespace {

template <typename T>
using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using ConstMap = Eigen::Map<const RowMat<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using MutMap = Eigen::Map<RowMat<T>, 0, Eigen::OuterStride<>>;

// C rows [r0, r1) of the product.
template <typename T>
void GemmRows(bool ta, bool tb, int64_t r0, int64_t r1, int64_t n, int64_t k, T alpha, const T* a, int64_t lda,
              const T* b, int64_t ldb, T beta, T* c, int64_t ldc) {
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

}  // namespace

template <typename T>
void GemmSerial(bool ta, bool tb, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b,
                int64_t ldb, T beta, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  GemmRows(ta, tb, 0, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

template <typename T>
void Gemm(bool ta, bool tb, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b, int64_t ldb,
          T beta, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  const double flops = 2.0 * m * n * k;
  const int threads = MaxThreads();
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
