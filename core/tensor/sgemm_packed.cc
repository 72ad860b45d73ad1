// Packed AVX-512 SGEMM. Loop nest (BLIS): for each KC×NC block of op(B), pack it into 32-wide
// column panels; for each MC-row block of op(A), read a row-major A in place or pack a
// transposed one into 12-row panels; then a 12×32 register tile (24 zmm accumulators, 2 loads +
// 12 broadcasts per k) sweeps the block.
// Block sizes are constants, so every C element sums its K terms in the same order whatever
// the thread count: results are bit-identical for any --threads.
#include "core/tensor/sgemm_packed.h"

#include <algorithm>
#include <cstring>

#include "core/parallel/parallel.h"
#include "core/tensor/tensor.h"
#include "core/util/check.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace g2p::detail {

#if defined(__AVX512F__)
namespace {

constexpr int64_t kMr = 12, kNr = 32;  // register tile: 12 rows × two 16-float vectors
constexpr int64_t kKc = 256;           // K per block: a 12×256 A panel + 32×256 B panel stay in L1/L2
constexpr int64_t kMc = 96;            // rows per A block (8 panels, 96 KiB packed)
constexpr int64_t kNc = 3072;          // columns per B block (3 MiB packed, L3)

struct Operand {
  const float* p;
  int64_t ld;
  bool trans;
  float at(int64_t r, int64_t c) const { return trans ? p[c * ld + r] : p[r * ld + c]; }
};

// The mask of a vector's first n lanes (none for n ≤ 0, all 16 for n ≥ 16): the partial rows
// and columns at a block's edge are moved with it rather than by a variable-length copy.
__mmask16 FirstLanes(int64_t n) {
  return n >= 16 ? static_cast<__mmask16>(0xffff) : n <= 0 ? 0 : static_cast<__mmask16>((1u << n) - 1);
}

// Packs rows [i0, i0+mc) × K range [k0, k0+kc) of op(A) = Aᵀ (A stored K×M: op(A)'s rows are
// its columns) into panels of kMr rows, k-major, zero-padding the last panel. k outermost, so each
// k reads mc contiguous values of one stored row (panel by panel, each k read 12 values of a
// different row, a cache miss apiece), and one masked vector move per panel (a variable-length
// memcpy became a `rep movs`, 7 % of a UNet training step).
void PackTransposedA(const Operand& a, int64_t i0, int64_t mc, int64_t k0, int64_t kc, float* dst) {
  const __mmask16 kPanel = FirstLanes(kMr);
  for (int64_t k = 0; k < kc; ++k) {
    const float* src = a.p + (k0 + k) * a.ld + i0;
    for (int64_t p = 0; p < mc; p += kMr) {
      const __mmask16 valid = FirstLanes(std::min(kMr, mc - p));
      _mm512_mask_storeu_ps(dst + p * kc + k * kMr, kPanel, _mm512_maskz_loadu_ps(valid, src + p));
    }
  }
}

// dst[k·ldd + r] = src[r·lds + k] for r, k < 16: four rounds of in-lane and cross-lane shuffles
// (32-bit pairs, 64-bit pairs, 128-bit quarters twice), 16 loads and 16 stores.
// GCC 12 reports the _mm512_undefined_ps inside these shuffles' intrinsics as uninitialised.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
void Transpose16x16(const float* src, int64_t lds, float* dst, int64_t ldd) {
  __m512 r[16], t[16];
  for (int i = 0; i < 16; ++i) r[i] = _mm512_loadu_ps(src + i * lds);
  for (int i = 0; i < 16; i += 2) {  // t[i]: rows i, i+1 interleaved by element
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4)
    for (int h = 0; h < 2; ++h) {  // r: rows i…i+3 interleaved by element
      const __m512d a = _mm512_castps_pd(t[i + h]), c = _mm512_castps_pd(t[i + 2 + h]);
      r[i + 2 * h] = _mm512_castpd_ps(_mm512_unpacklo_pd(a, c));
      r[i + 2 * h + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(a, c));
    }
  for (int i = 0; i < 4; ++i) {  // t: 128-bit quarters of row groups 0–3 with 4–7, 8–11 with 12–15
    t[i] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0x88);
    t[i + 4] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0xdd);
    t[i + 8] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0x88);
    t[i + 12] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0xdd);
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
    r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xdd);
  }
  for (int q = 0; q < 16; ++q) _mm512_storeu_ps(dst + q * ldd, r[q]);  // r[q]: column q, rows in order
}
#pragma GCC diagnostic pop

// Packs panel q (columns [j, j+kNr)) of op(B) rows [k0, k0+kc), zero-padding columns ≥ n.
void PackBPanel(const Operand& b, int64_t k0, int64_t kc, int64_t j, int64_t n, float* dst) {
  const int64_t cols = std::min(kNr, n - j);
  if (!b.trans && cols == kNr) {
    // Two vector copies a row, inline: a memcpy call per 128-byte row was most of packing's time.
    for (int64_t k = 0; k < kc; ++k) {
      const float* src = b.p + (k0 + k) * b.ld + j;
      _mm512_storeu_ps(dst + k * kNr, _mm512_loadu_ps(src));
      _mm512_storeu_ps(dst + k * kNr + 16, _mm512_loadu_ps(src + 16));
    }
  } else if (!b.trans) {  // a last, partial panel: masked copies (a variable memcpy is a slow `rep movs`)
    const __mmask16 m0 = FirstLanes(cols), m1 = FirstLanes(cols - 16);
    for (int64_t k = 0; k < kc; ++k) {
      const float* src = b.p + (k0 + k) * b.ld + j;
      _mm512_mask_storeu_ps(dst + k * kNr, m0, _mm512_maskz_loadu_ps(m0, src));
      _mm512_mask_storeu_ps(dst + k * kNr + 16, m1, _mm512_maskz_loadu_ps(m1, src + 16));
    }
  } else if (cols == kNr) {
    // A full panel of x·Wᵀ's weights (or a conv's columns in its weight gradient): 16 stored rows'
    // next 16 values are transposed in registers, a block of 16 k at a time, for each half of the
    // panel. (Gathering each k's 16 values was a sixth of a small-batch linear layer's time before,
    // and twice the transposes' time on either vendor's AVX-512.)
    int64_t k = 0;
    for (; k + 16 <= kc; k += 16)
      for (int64_t half = 0; half < 2; ++half)
        Transpose16x16(b.p + (j + 16 * half) * b.ld + k0 + k, b.ld, dst + k * kNr + 16 * half, kNr);
    for (; k < kc; ++k)
      for (int64_t c = 0; c < kNr; ++c) dst[k * kNr + c] = b.p[(j + c) * b.ld + k0 + k];
  } else {
    for (int64_t c = 0; c < cols; ++c) {  // stored row j+c holds column j+c of op(B)
      const float* src = b.p + (j + c) * b.ld + k0;
      for (int64_t k = 0; k < kc; ++k) dst[k * kNr + c] = src[k];
    }
  }
  if (cols < kNr)
    for (int64_t k = 0; k < kc; ++k) std::fill(dst + k * kNr + cols, dst + (k + 1) * kNr, 0.0f);
}

// acc[12][2] += Σ_k a[k][i] · b[k][0..31]
#define G2P_FMA_ROW(i)                          \
  {                                             \
    const __m512 ai = _mm512_set1_ps(a[i]);     \
    c##i##0 = _mm512_fmadd_ps(ai, b0, c##i##0); \
    c##i##1 = _mm512_fmadd_ps(ai, b1, c##i##1); \
  }
#define G2P_ROWS(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11)
#define G2P_ZERO(i) __m512 c##i##0 = _mm512_setzero_ps(), c##i##1 = _mm512_setzero_ps();
#define G2P_SPILL(i)                        \
  _mm512_storeu_ps(out + i * kNr, c##i##0); \
  _mm512_storeu_ps(out + i * kNr + 16, c##i##1);

// The 12×32 tile product over kc steps, written to out[12][32]. Out of line and not unrolled:
// inlined and unrolled, GCC 12 runs out of the 32 zmm registers and spills the B vectors.
[[gnu::noinline]] void Kernel(int64_t kc, const float* a, const float* b, float* out) {
  G2P_ROWS(G2P_ZERO)
#pragma GCC unroll 1
  for (int64_t k = 0; k < kc; ++k) {
    const __m512 b0 = _mm512_loadu_ps(b), b1 = _mm512_loadu_ps(b + 16);
    _mm_prefetch(reinterpret_cast<const char*>(b + 8 * kNr), _MM_HINT_T0);
    G2P_ROWS(G2P_FMA_ROW)
    a += kMr;
    b += kNr;
  }
  G2P_ROWS(G2P_SPILL)
}
// The same tile reading op(A)'s 12 rows where they are stored (row-major A, row r at a + r·lda;
// rows past `rows` repeat the last, their sums discarded by Store) instead of from a packed
// panel: the same products in the same order, so the same bits, without the packing, which costs
// a scalar transpose of every element of A per product — a fifth of the time when N is a few
// hundred (a batched UNet's convolutions, a transformer's linear layers). Two base pointers and
// byte strides of 1, 3 and 5 rows reach the 12 rows through x86's base + index·scale addressing,
// so the loop holds no row pointers of its own (twelve would not fit the general registers).
[[gnu::noinline]] void KernelRows(int64_t kc, const float* a, int64_t lda, int64_t rows, const float* b, float* out) {
  // A last, short panel: copy its rows so the unrolled loop reads only valid memory. The copy lives
  // for the whole function because the loop below reads it through `a`.
  alignas(64) float tail[kMr * kKc];
  if (rows < kMr) {
    for (int64_t r = 0; r < kMr; ++r) std::memcpy(tail + r * kc, a + std::min(r, rows - 1) * lda, kc * sizeof(float));
    a = tail;
    lda = kc;
    rows = kMr;
  }
  const char* p0 = reinterpret_cast<const char*>(a);
  const int64_t s1 = lda * static_cast<int64_t>(sizeof(float)), s3 = 3 * s1, s5 = 5 * s1;
  const char* p5 = p0 + s5;
  const auto at = [](const char* base, int64_t offset) {
    return *reinterpret_cast<const float*>(base + offset);
  };
  G2P_ROWS(G2P_ZERO)
#pragma GCC unroll 1
  for (int64_t k = 0; k < kc; ++k) {
    const __m512 b0 = _mm512_loadu_ps(b), b1 = _mm512_loadu_ps(b + 16);
    _mm_prefetch(reinterpret_cast<const char*>(b + 8 * kNr), _MM_HINT_T0);
    const float x[kMr] = {at(p0, 0),  at(p0, s1),     at(p0, 2 * s1), at(p0, s3),     at(p0, 4 * s1), at(p5, 0),
                          at(p5, s1), at(p5, 2 * s1), at(p5, s3),     at(p5, 4 * s1), at(p5, 5 * s1), at(p5, 6 * s1)};
    const float* a = x;  // G2P_FMA_ROW reads a[i]
    G2P_ROWS(G2P_FMA_ROW)
    p0 += sizeof(float);
    p5 += sizeof(float);
    b += kNr;
  }
  G2P_ROWS(G2P_SPILL)
}
#undef G2P_FMA_ROW
#undef G2P_ROWS
#undef G2P_ZERO
#undef G2P_SPILL

// C tile ← beta·C + alpha·tile (+ bias, a row of cols values, for every row) over its valid
// rows × cols. The bias is added as C pre-filled with it and beta = 1 would add it: one rounding
// of alpha·tile + bias, so the bits are those of the pre-fill, without its pass over C.
void Store(const float* tile, int64_t rows, int64_t cols, float alpha, float beta, const float* bias, float* c,
           int64_t ldc) {
  const __mmask16 m0 = FirstLanes(cols), m1 = FirstLanes(cols - 16);
  const __m512 va = _mm512_set1_ps(alpha), vb = _mm512_set1_ps(beta);
  const __m512 b0 = bias ? _mm512_maskz_loadu_ps(m0, bias) : _mm512_setzero_ps();
  const __m512 b1 = bias ? _mm512_maskz_loadu_ps(m1, bias + 16) : _mm512_setzero_ps();
  for (int64_t r = 0; r < rows; ++r) {
    float* row = c + r * ldc;
    __m512 t0 = _mm512_mul_ps(va, _mm512_loadu_ps(tile + r * kNr));
    __m512 t1 = _mm512_mul_ps(va, _mm512_loadu_ps(tile + r * kNr + 16));
    if (beta != 0.0f) {
      t0 = _mm512_fmadd_ps(vb, _mm512_maskz_loadu_ps(m0, row), t0);
      t1 = _mm512_fmadd_ps(vb, _mm512_maskz_loadu_ps(m1, row + 16), t1);
    } else if (bias) {
      t0 = _mm512_add_ps(b0, t0);
      t1 = _mm512_add_ps(b1, t1);
    }
    _mm512_mask_storeu_ps(row, m0, t0);
    _mm512_mask_storeu_ps(row + 16, m1, t1);
  }
}

// One MC×NC block of C against the packed B block. A row-major A is read in place (KernelRows);
// a transposed one is packed (a copy per k, cheap) so the tile reads it contiguously.
void BlockProduct(const Operand& a, const float* bpack, int64_t i0, int64_t mc, int64_t j0, int64_t nc, int64_t k0,
                  int64_t kc, float alpha, float beta, const float* bias, float* c, int64_t ldc, float* apack) {
  if (a.trans) PackTransposedA(a, i0, mc, k0, kc, apack);
  alignas(64) float tile[kMr * kNr];
  for (int64_t jr = 0; jr < nc; jr += kNr) {
    const float* bp = bpack + (jr / kNr) * kc * kNr;
    for (int64_t ir = 0; ir < mc; ir += kMr) {
      const int64_t rows = std::min(kMr, mc - ir);
      if (a.trans)
        Kernel(kc, apack + ir * kc, bp, tile);
      else
        KernelRows(kc, a.p + (i0 + ir) * a.ld + k0, a.ld, rows, bp, tile);
      Store(tile, rows, std::min(kNr, nc - jr), alpha, beta, bias ? bias + j0 + jr : nullptr,
            c + (i0 + ir) * ldc + j0 + jr, ldc);
    }
  }
}

// How one K block's products are divided into work items: row blocks of at most kMc rows, as
// even as whole 12-row panels allow, and, when there are too few of them to keep the threads
// busy (a weight gradient's 128 rows made a block of 96 and one of 32), column chunks of B's
// panels too. Neither changes any C element's order of summation (only kKc does), so the bits
// are the same for every split.
struct Split {
  int64_t mc, row_blocks, panels_per_chunk, col_chunks;
};

Split SplitOf(int64_t m, int64_t panels, bool parallel) {
  constexpr int64_t kItems = 4;  // work items wanted when parallel: two a thread on 2 cores
  Split s;
  s.row_blocks = (m + kMc - 1) / kMc;
  s.mc = ((m + s.row_blocks - 1) / s.row_blocks + kMr - 1) / kMr * kMr;
  s.row_blocks = (m + s.mc - 1) / s.mc;
  const int64_t chunks = parallel ? std::min(panels, (kItems + s.row_blocks - 1) / s.row_blocks) : 1;
  s.panels_per_chunk = (panels + chunks - 1) / chunks;
  s.col_chunks = (panels + s.panels_per_chunk - 1) / s.panels_per_chunk;
  return s;
}

}  // namespace

bool PackedSgemmAvailable() {
  return true;
}

void PackedSgemm(bool ta, bool tb, int64_t m, int64_t n, int64_t k, float alpha, const float* a, int64_t lda,
                 const float* b, int64_t ldb, float beta, float* c, int64_t ldc, bool parallel, const float* bias) {
  G2P_CHECK(!bias || beta == 0.0f, "a bias row replaces C's old contents", beta);
  const Operand A{a, lda, ta}, B{b, ldb, tb};
  if (k == 0) {  // C ← beta·C (+ bias)
    for (int64_t i = 0; i < m; ++i)
      for (int64_t j = 0; j < n; ++j) c[i * ldc + j] = bias ? bias[j] : beta == 0.0f ? 0.0f : beta * c[i * ldc + j];
    return;
  }
  const int64_t nc_max = std::min(kNc, (n + kNr - 1) / kNr * kNr);
  Tensor bpack = Tensor::Empty({kKc * nc_max});
  for (int64_t j0 = 0; j0 < n; j0 += kNc) {
    const int64_t nc = std::min(kNc, n - j0), panels = (nc + kNr - 1) / kNr;
    const Split split = SplitOf(m, panels, parallel);
    for (int64_t k0 = 0; k0 < k; k0 += kKc) {
      const int64_t kc = std::min(kKc, k - k0);
      const float b_eff = k0 == 0 ? beta : 1.0f;  // later K blocks accumulate
      const float* bias_eff = k0 == 0 ? bias : nullptr;
      auto pack_b = [&](int64_t lo, int64_t hi) {
        for (int64_t q = lo; q < hi; ++q) PackBPanel(B, k0, kc, j0 + q * kNr, j0 + nc, bpack.data() + q * kc * kNr);
      };
      // Work item t: row block t / col_chunks against column chunk t % col_chunks.
      auto tiles = [&](int64_t lo, int64_t hi) {
        Tensor apack = Tensor::Empty({kMc * kc});
        for (int64_t t = lo; t < hi; ++t) {
          const int64_t i0 = (t / split.col_chunks) * split.mc, q0 = (t % split.col_chunks) * split.panels_per_chunk;
          const int64_t jc = j0 + q0 * kNr, ncc = std::min(split.panels_per_chunk * kNr, j0 + nc - jc);
          BlockProduct(A, bpack.data() + q0 * kc * kNr, i0, std::min(split.mc, m - i0), jc, ncc, k0, kc, alpha, b_eff,
                       bias_eff, c, ldc, apack.data());
        }
      };
      if (parallel) {
        ParallelFor(panels, 4, pack_b);
        ParallelFor(split.row_blocks * split.col_chunks, 1, tiles);
      } else {
        pack_b(0, panels);
        tiles(0, split.row_blocks * split.col_chunks);
      }
    }
  }
}

#else  // no AVX-512: Gemm<float> stays on Eigen

bool PackedSgemmAvailable() {
  return false;
}
void PackedSgemm(bool, bool, int64_t, int64_t, int64_t, float, const float*, int64_t, const float*, int64_t, float,
                 float*, int64_t, bool, const float*) {}

#endif

}  // namespace g2p::detail
