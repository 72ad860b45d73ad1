// Counter-based random numbers on a SplitMix64-style mixer.
#include "core/random/rng.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p {
namespace {

// SplitMix64's finaliser: a bijective mix with full avalanche, cheap enough for every draw.
inline uint64_t Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
inline uint64_t At(uint64_t key, uint64_t counter) {
  return Mix(key + Mix(counter * 0x9e3779b97f4a7c15ULL));
}
inline double ToUnit(uint64_t x) {
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}
// Box–Muller from two independent draws at (2k, 2k+1); 1-u keeps the log away from 0.
inline double NormalAt(uint64_t key, uint64_t k) {
  key = Mix(key ^ 0xa0761d6478bd642fULL);  // normals draw from a key of their own
  const double u1 = 1.0 - ToUnit(At(key, 2 * k)), u2 = ToUnit(At(key, 2 * k + 1));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

Rng::Rng(uint64_t seed, uint64_t stream) : key_(Mix(Mix(seed) ^ (stream * 0xd1b54a32d192ed03ULL + 1))) {}

uint64_t Rng::NextU64() {
  return At(key_, counter_++);
}
double Rng::Uniform() {
  return ToUnit(NextU64());
}
double Rng::Uniform(double lo, double hi) {
  return lo + (hi - lo) * Uniform();
}

double Rng::Normal(double mean, double stddev) {
  const double z = NormalAt(key_, counter_);
  counter_ += 1;  // normal k uses raw draws 2k, 2k+1 of a derived key: no overlap with uniforms
  return mean + stddev * z;
}

int64_t Rng::Integer(int64_t lo, int64_t hi) {
  G2P_CHECK(hi > lo, lo, hi);
  const uint64_t range = static_cast<uint64_t>(hi - lo);
  // Rejection sampling removes modulo bias.
  const uint64_t limit = UINT64_MAX - UINT64_MAX % range;
  uint64_t x;
  do x = NextU64();
  while (x >= limit);
  return lo + static_cast<int64_t>(x % range);
}

std::vector<int64_t> Rng::Permutation(int64_t n) {
  std::vector<int64_t> p(n);
  for (int64_t i = 0; i < n; ++i) p[i] = i;
  for (int64_t i = n - 1; i > 0; --i) std::swap(p[i], p[Integer(0, i + 1)]);  // Fisher–Yates
  return p;
}

template <typename T>
void Rng::FillUniform(TensorT<T>& t, double lo, double hi) {
  G2P_CHECK(t.is_contiguous());
  T* d = t.data();
  const uint64_t key = key_, base = counter_;
  ParallelFor(t.numel(), 1 << 15, [&](int64_t a, int64_t b) {
    for (int64_t i = a; i < b; ++i) d[i] = static_cast<T>(lo + (hi - lo) * ToUnit(At(key, base + i)));
  });
  counter_ += t.numel();
}

template <typename T>
void Rng::FillNormal(TensorT<T>& t, double mean, double stddev) {
  G2P_CHECK(t.is_contiguous());
  T* d = t.data();
  const uint64_t key = key_, base = counter_;
  ParallelFor(t.numel(), 1 << 15, [&](int64_t a, int64_t b) {
    for (int64_t i = a; i < b; ++i) d[i] = static_cast<T>(mean + stddev * NormalAt(key, base + i));
  });
  counter_ += t.numel();
}

void Rng::FillKeep(uint8_t* keep, int64_t n, double p) {
  G2P_CHECK(p >= 0.0 && p < 1.0 && n >= 0, p, n);
  const uint64_t key = Mix(key_ ^ 0x8bb84b93962eacc9ULL);  // no overlap with uniforms or normals
  const uint64_t drop_below = static_cast<uint64_t>(std::llround(p * 0x1.0p32)), base = counter_;
  // Draw j decides element j by its low half and element m + j by its high half: two contiguous
  // streams of flags, so the loop vectorises (interleaved byte stores would not).
  const int64_t m = (n + 1) / 2, high = n - m;
  // SplitMix64 itself (state key + k·golden, one finalising mix): a full-period generator that
  // passes BigCrush, enough for drop decisions.
  const auto draw = [key, base](int64_t j) {
    return Mix(key + (base + static_cast<uint64_t>(j)) * 0x9e3779b97f4a7c15ULL);
  };
  ParallelFor(m, 1 << 14, [&](int64_t a, int64_t b) {
    // Everything in locals: a byte store may alias any captured reference, which would make the
    // compiler reload them all after each flag and give up vectorising.
    const uint64_t t = drop_below;
    const auto d = draw;
    uint8_t* __restrict lows = keep;
    uint8_t* __restrict highs = keep + m;
    const int64_t both = std::min(b, high);
    for (int64_t j = a; j < both; ++j) {
      const uint64_t z = d(j);
      lows[j] = (z & 0xffffffffULL) >= t;
      highs[j] = (z >> 32) >= t;
    }
    for (int64_t j = std::max(a, both); j < b; ++j) lows[j] = (d(j) & 0xffffffffULL) >= t;  // odd n's last
  });
  counter_ += static_cast<uint64_t>(m);
}

Rng Rng::Fork(uint64_t stream) const {
  Rng r(0);
  r.key_ = Mix(key_ ^ Mix(stream + 0x632be59bd9b4e019ULL));
  return r;
}

template void Rng::FillUniform(Tensor&, double, double);
template void Rng::FillUniform(Tensor64&, double, double);
template void Rng::FillNormal(Tensor&, double, double);
template void Rng::FillNormal(Tensor64&, double, double);

}  // namespace g2p
