// Counter-based random numbers: value k of stream (seed, stream) is a hash of the three, so a
// stream is the same however it is split across threads and whatever --threads is.
#pragma once

#include <cstdint>
#include <vector>

#include "core/tensor/tensor.h"

namespace g2p {

class Rng {
 public:
  explicit Rng(uint64_t seed, uint64_t stream = 0);

  uint64_t NextU64();
  double Uniform();  // [0, 1)
  double Uniform(double lo, double hi);
  double Normal(double mean = 0.0, double stddev = 1.0);
  int64_t Integer(int64_t lo, int64_t hi);  // uniform in [lo, hi)
  std::vector<int64_t> Permutation(int64_t n);
  bool Bernoulli(double p) { return Uniform() < p; }

  // Fill whole tensors, parallel, element i drawn from counter position i of this stream.
  template <typename T>
  void FillUniform(TensorT<T>& t, double lo, double hi);
  template <typename T>
  void FillNormal(TensorT<T>& t, double mean, double stddev);

  // Dropout's keep flags, keep[i] = 1 with probability 1 − p, else 0, parallel. From a stream of
  // their own: counter position j is one SplitMix64 mix whose two 32-bit halves decide elements
  // j and ⌈n/2⌉ + j — a quarter of FillUniform's mixing per element, which matters at the millions
  // of elements a transformer's training step drops. p is resolved to 2⁻³².
  void FillKeep(uint8_t* keep, int64_t n, double p);

  Rng Fork(uint64_t stream) const;  // an independent stream derived from this one's key

  uint64_t counter() const { return counter_; }

 private:
  uint64_t key_;
  uint64_t counter_ = 0;
};

}  // namespace g2p
