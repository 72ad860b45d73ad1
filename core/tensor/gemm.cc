// Row-major GEMM: float32 on the packed AVX-512 kernel where it pays (sgemm_packed.cc), else on
// Eigen. Eigen runs single-threaded here (no OpenMP); large Eigen products are split into row
// blocks of C that TBB runs in parallel.
#include "core/tensor/gemm.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <atomic>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/parallel/parallel.h"
#include "core/tensor/sgemm_packed.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using ConstMap = Eigen::Map<const RowMat<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using MutMap = Eigen::Map<RowMat<T>, 0, Eigen::OuterStride<>>;

// C = αA·B + βC for a narrow B (n ≤ 16 columns, neither operand transposed): a convolution over
// a few time steps at batch 1, or attention's products with one head's 16 columns. Eigen would
// pack A, the big operand, on every call and spend more time packing than multiplying. Two
// forms, both vectorised with R rows of A sharing each load of B and the accumulators kept in
// registers (as plain arrays indexed in an auto-vectorised loop, the compiler kept them on the
// stack and every multiply-add went through a store and a reload):
// - dot products: C[i, j] = A's row i · B's column j (copied out once, contiguous), summed in a
//   vector's lanes — for long K and few columns (a UNet's 256 × 1,280 weights over 4 steps);
// - rows: C[i, :] += A[i, p] · B[p, :], one vector per B row — when B's rows (nearly) fill a
//   vector or K is short, where summing the dot products' lanes would cost more than their
//   multiply-adds (attention over 40 tokens in 16-wide heads).
// Each row of C sums its terms in one fixed order whichever block it falls in, so results do not
// depend on how rows are split between threads.
#if defined(__AVX512F__)
constexpr int kVecBytes = 64;
#else
constexpr int kVecBytes = 32;
#endif
// GCC's vector extension (a zmm on AVX-512, a ymm on AVX2); it does not apply to a template
// parameter, hence one alias per element type.
using VecF = float __attribute__((vector_size(kVecBytes)));
using VecD = double __attribute__((vector_size(kVecBytes)));

template <typename T>
struct NarrowVec {
  using V = std::conditional_t<std::is_same_v<T, float>, VecF, VecD>;
  static constexpr int kLanes = kVecBytes / static_cast<int>(sizeof(T));
  static V Load(const T* p) {
    V v;
    __builtin_memcpy(&v, p, sizeof(V));
    return v;
  }
};

template <typename T>
void StoreScaled(T sum, T alpha, T beta, T* c) {
  *c = alpha * sum + (beta == T(0) ? T(0) : beta * *c);
}

// Dot-product form, rows [i, i + R): lane-wise over K, then the lanes left to right, then K's tail.
template <typename T, int N, int R>
void DotBlock(int64_t i, int64_t k, T alpha, const T* a, int64_t lda, const T* bt, T beta, T* c, int64_t ldc) {
  using Vec = NarrowVec<T>;
  constexpr int kLanes = Vec::kLanes;
  typename Vec::V acc[R][N] = {};
  const int64_t body = k / kLanes * kLanes;
  for (int64_t p = 0; p < body; p += kLanes) {
    typename Vec::V av[R];
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) av[r] = Vec::Load(a + (i + r) * lda + p);
#pragma GCC unroll 16
    for (int j = 0; j < N; ++j) {
      const typename Vec::V bv = Vec::Load(bt + j * k + p);
#pragma GCC unroll 4
      for (int r = 0; r < R; ++r) acc[r][j] += av[r] * bv;
    }
  }
  for (int r = 0; r < R; ++r) {
    const T* ai = a + (i + r) * lda;
    for (int j = 0; j < N; ++j) {
      T sum = 0;
      for (int l = 0; l < kLanes; ++l) sum += acc[r][j][l];
      for (int64_t p = body; p < k; ++p) sum += ai[p] * bt[j * k + p];
      StoreScaled(sum, alpha, beta, c + (i + r) * ldc + j);
    }
  }
}

// Summing a dot product's lanes costs about a multiply-add per lane; the row form wastes the
// lanes past n on every multiply-add. Whichever costs fewer (per row: k·n/L + L·n against k·NV).
template <typename T>
bool UseRowForm(int64_t n, int64_t k) {
  constexpr int kLanes = NarrowVec<T>::kLanes;
  return k * ((n + kLanes - 1) / kLanes) * kLanes < k * n + int64_t{kLanes} * kLanes * n;
}

// Rows [r0, r1) in blocks of R rows (block(i, rows) with rows an integral constant R), then the
// leftover rows one at a time.
template <int R, typename Block>
void InRowBlocks(int64_t r0, int64_t r1, Block&& block) {
  int64_t i = r0;
  for (; i + R <= r1; i += R) block(i, std::integral_constant<int, R>{});
  for (; i < r1; ++i) block(i, std::integral_constant<int, 1>{});
}

template <typename T, int N>
void NarrowRows(int64_t r0, int64_t r1, int64_t k, T alpha, const T* a, int64_t lda, const T* b, int64_t ldb, T beta,
                T* c, int64_t ldc) {
  constexpr int kRows = N <= 4 ? 4 : N <= 8 ? 2 : 1;  // R · N ≤ 16 accumulators
  std::vector<T> bt(static_cast<size_t>(N) * k);      // Bᵀ: column j contiguous
  for (int64_t p = 0; p < k; ++p)
    for (int j = 0; j < N; ++j) bt[j * k + p] = b[p * ldb + j];
  InRowBlocks<kRows>(r0, r1, [&](int64_t i, auto rows) {
    DotBlock<T, N, decltype(rows)::value>(i, k, alpha, a, lda, bt.data(), beta, c, ldc);
  });
}

constexpr int64_t kNarrow = 16;

template <typename T, size_t... W>
constexpr auto NarrowTable(std::index_sequence<W...>) {
  return std::array{&NarrowRows<T, static_cast<int>(W) + 1>...};
}

// op(A) read where it is stored: element (i, p) at p[i·row + p·step] (row-major A: row = lda,
// step = 1; a transposed one: row = 1, step = lda, so R rows of one k are R adjacent values).
template <typename T>
struct ARows {
  const T* p;
  int64_t row, step;
  T at(int64_t i, int64_t k) const { return p[i * row + k * step]; }
};

// C ← α·acc + β·C for one row of n values held in NV vectors: whole vectors moved as vectors,
// the last partial one through a buffer (extracting lanes one by one was most of a small
// product's time).
template <typename T, int NV>
void StoreRow(const typename NarrowVec<T>::V (&acc)[NV], int64_t n, T alpha, T beta, T* c) {
  using Vec = NarrowVec<T>;
  constexpr int kLanes = Vec::kLanes;
  for (int v = 0; v < NV && v * kLanes < n; ++v) {
    typename Vec::V out = alpha * acc[v];
    const int64_t lanes = std::min<int64_t>(kLanes, n - v * kLanes);
    if (lanes == kLanes) {
      if (beta != T(0)) out += beta * Vec::Load(c + v * kLanes);
      __builtin_memcpy(c + v * kLanes, &out, sizeof(out));
      continue;
    }
    T part[kLanes];
    __builtin_memcpy(part, &out, sizeof(out));
    for (int64_t j = 0; j < lanes; ++j) c[v * kLanes + j] = part[j] + (beta == T(0) ? T(0) : beta * c[v * kLanes + j]);
  }
}

// Row form, rows [i, i + R): C[i, :] += A[i, p] · B[p, :] with B's rows zero-padded to NV vectors
// (bpad), K in order — when B's rows (nearly) fill a few vectors or K is short, where summing
// dot products' lanes would cost more than their multiply-adds (attention over 66 tokens in
// 16-wide heads: its scores, and its value and key gradients through a transposed A).
template <typename T, int NV, int R>
void RowBlock(int64_t i, int64_t n, int64_t k, T alpha, ARows<T> a, const T* bpad, T beta, T* c, int64_t ldc) {
  using Vec = NarrowVec<T>;
  constexpr int kLanes = Vec::kLanes;
  typename Vec::V acc[R][NV] = {};
  for (int64_t p = 0; p < k; ++p) {
    typename Vec::V bv[NV];
#pragma GCC unroll 6
    for (int v = 0; v < NV; ++v) bv[v] = Vec::Load(bpad + (p * NV + v) * kLanes);
#pragma GCC unroll 8
    for (int r = 0; r < R; ++r) {
      const T x = a.at(i + r, p);
#pragma GCC unroll 6
      for (int v = 0; v < NV; ++v) acc[r][v] += x * bv[v];
    }
  }
  for (int r = 0; r < R; ++r) StoreRow<T, NV>(acc[r], n, alpha, beta, c + (i + r) * ldc);
}

// op(B) (k × n) as k rows of NV vectors, zero-padded, into the thread's buffer.
template <typename T>
const T* PaddedB(const T* b, int64_t ldb, bool tb, int64_t k, int64_t n, int nv) {
  constexpr int kLanes = NarrowVec<T>::kLanes;
  thread_local std::vector<T> pad;
  pad.assign(static_cast<size_t>(k) * nv * kLanes, T(0));
  if (!tb) {
    for (int64_t p = 0; p < k; ++p) std::copy(b + p * ldb, b + p * ldb + n, pad.begin() + p * nv * kLanes);
  } else {
    for (int64_t j = 0; j < n; ++j)  // stored row j of B holds column j of op(B)
      for (int64_t p = 0; p < k; ++p) pad[p * nv * kLanes + j] = b[j * ldb + p];
  }
  return pad.data();
}

template <typename T, int NV>
void RowFormRows(int64_t r0, int64_t r1, int64_t n, int64_t k, T alpha, ARows<T> a, const T* bpad, T beta, T* c,
                 int64_t ldc) {
  constexpr int kRows = NV == 1 ? 8 : 4;  // enough independent accumulators to hide FMA latency
  InRowBlocks<kRows>(r0, r1, [&](int64_t i, auto rows) {
    RowBlock<T, NV, decltype(rows)::value>(i, n, k, alpha, a, bpad, beta, c, ldc);
  });
}

template <typename T, size_t... V>
constexpr auto RowFormTable(std::index_sequence<V...>) {
  return std::array{&RowFormRows<T, static_cast<int>(V) + 1>...};
}

// The widest C the row form takes: six vectors of floats (attention over up to 96 tokens), with
// K short enough that the padded B stays in L2. It reads a transposed A in place and pads a
// transposed B as it pads any B, where Eigen packed both operands of these small products and
// spent more time packing than multiplying. (Products the packed kernel takes never get here.)
constexpr int64_t kRowFormVectors = 6, kRowFormMaxK = 256;

// C rows [r0, r1) of the product by a narrow or row form, if one takes it (else false).
template <typename T>
bool SmallRows(bool ta, bool tb, int64_t r0, int64_t r1, int64_t n, int64_t k, T alpha, const T* a, int64_t lda,
               const T* b, int64_t ldb, T beta, T* c, int64_t ldc) {
  constexpr int kLanes = NarrowVec<T>::kLanes;
  const int nv = static_cast<int>((n + kLanes - 1) / kLanes);
  // A choice by n and k alone, never by the rows at hand: a product split into row blocks between
  // threads then takes the same path in every block, whatever the thread count.
  if (nv > kRowFormVectors || (n > kNarrow && k > kRowFormMaxK)) return false;
  if (!ta && !tb && n <= kNarrow && !UseRowForm<T>(n, k)) {
    static constexpr auto table = NarrowTable<T>(std::make_index_sequence<kNarrow>());
    table[n - 1](r0, r1, k, alpha, a, lda, b, ldb, beta, c, ldc);
    return true;
  }
  const ARows<T> ar = ta ? ARows<T>{a, 1, lda} : ARows<T>{a, lda, 1};
  const T* bpad = PaddedB(b, ldb, tb, k, n, nv);
  static constexpr auto table = RowFormTable<T>(std::make_index_sequence<kRowFormVectors>());
  table[nv - 1](r0, r1, n, k, alpha, ar, bpad, beta, c, ldc);
  return true;
}

// C rows [r0, r1) of the product.
template <typename T>
void GemmRows(bool ta, bool tb, int64_t r0, int64_t r1, int64_t n, int64_t k, T alpha, const T* a, int64_t lda,
              const T* b, int64_t ldb, T beta, T* c, int64_t ldc) {
  if (SmallRows(ta, tb, r0, r1, n, k, alpha, a, lda, b, ldb, beta, c, ldc)) return;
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

// Whether the packed kernel splits its row blocks across threads: only for products big enough
// to pay for the fork.
bool SplitPacked(int64_t m, int64_t n, int64_t k) {
  return MaxThreads() > 1 && 2.0 * m * n * k >= 4e6;
}

std::atomic<bool> counting_gemms{false};
std::atomic<int64_t> counted_multiply_adds{0};

void Count(int64_t m, int64_t n, int64_t k) {
  if (counting_gemms.load(std::memory_order_relaxed))
    counted_multiply_adds.fetch_add(m * n * k, std::memory_order_relaxed);
}

}  // namespace

GemmCount::GemmCount() {
  G2P_CHECK(!counting_gemms.exchange(true), "one GemmCount at a time");
  counted_multiply_adds.store(0);
}

GemmCount::~GemmCount() {
  counting_gemms.store(false);
}

int64_t GemmCount::multiply_adds() const {
  return counted_multiply_adds.load();
}

template <typename T>
void GemmSerial(bool ta, bool tb, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b,
                int64_t ldb, T beta, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  Count(m, n, k);
  if constexpr (std::is_same_v<T, float>) {
    if (UsePacked<T>(m, n, k)) return detail::PackedSgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, false);
  }
  GemmRows(ta, tb, 0, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
}

template <typename T>
void Gemm(bool ta, bool tb, int64_t m, int64_t n, int64_t k, T alpha, const T* a, int64_t lda, const T* b, int64_t ldb,
          T beta, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  Count(m, n, k);
  const double flops = 2.0 * m * n * k;
  const int threads = MaxThreads();
  if constexpr (std::is_same_v<T, float>) {
    if (UsePacked<T>(m, n, k))
      return detail::PackedSgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, SplitPacked(m, n, k));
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

template <typename T>
void GemmBias(bool ta, bool tb, int64_t m, int64_t n, int64_t k, const T* a, int64_t lda, const T* b, int64_t ldb,
              const T* bias, T* c, int64_t ldc) {
  if (m == 0 || n == 0) return;
  if constexpr (std::is_same_v<T, float>) {
    if (UsePacked<T>(m, n, k)) {
      Count(m, n, k);
      return detail::PackedSgemm(ta, tb, m, n, k, 1.0f, a, lda, b, ldb, 0.0f, c, ldc, SplitPacked(m, n, k), bias);
    }
  }
  for (int64_t r = 0; r < m; ++r) std::copy(bias, bias + n, c + r * ldc);
  Gemm<T>(ta, tb, m, n, k, T(1), a, lda, b, ldb, T(1), c, ldc);
}

template void Gemm<float>(bool, bool, int64_t, int64_t, int64_t, float, const float*, int64_t, const float*, int64_t,
                          float, float*, int64_t);
template void Gemm<double>(bool, bool, int64_t, int64_t, int64_t, double, const double*, int64_t, const double*,
                           int64_t, double, double*, int64_t);
template void GemmBias<float>(bool, bool, int64_t, int64_t, int64_t, const float*, int64_t, const float*, int64_t,
                              const float*, float*, int64_t);
template void GemmBias<double>(bool, bool, int64_t, int64_t, int64_t, const double*, int64_t, const double*, int64_t,
                               const double*, double*, int64_t);
template void GemmSerial<float>(bool, bool, int64_t, int64_t, int64_t, float, const float*, int64_t, const float*,
                                int64_t, float, float*, int64_t);
template void GemmSerial<double>(bool, bool, int64_t, int64_t, int64_t, double, const double*, int64_t, const double*,
                                 int64_t, double, double*, int64_t);

}  // namespace g2p
