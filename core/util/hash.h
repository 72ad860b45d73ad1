// Stable hashes: FNV-1a over text (configurations, episode names) and a word-at-a-time hash of
// bytes (feature tensors, files: data identity by content), neither changing between runs,
// platforms or library versions, unlike std::hash.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

namespace g2p {

inline constexpr uint64_t kFnvOffset = 1469598103934665603ull, kFnvPrime = 1099511628211ull;

inline uint64_t Fnv1a64(std::string_view s, uint64_t h = kFnvOffset) {
  for (unsigned char c : s) h = (h ^ c) * kFnvPrime;
  return h;
}

// FNV-1a's xor-multiply on 8-byte words, then the tail byte-wise and a final avalanche
// (MurmurHash3's fmix64): ~8× faster than byte-wise FNV on the gigabytes of a feature cache.
class ByteHasher {
 public:
  explicit ByteHasher(uint64_t h = kFnvOffset) : h_(h) {}
  // Pieces fed one after another hash as their concatenation would when every piece but the
  // last is a multiple of 8 bytes (rows of floats streamed from a file, say).
  void Add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, p + i, 8);
      h_ = (h_ ^ w) * kFnvPrime;
    }
    for (; i < n; ++i) h_ = (h_ ^ p[i]) * kFnvPrime;
  }
  uint64_t Finish() const {
    uint64_t h = h_;
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    return h;
  }

 private:
  uint64_t h_;
};

// One buffer; chain calls through `h` to hash several buffers as one.
inline uint64_t HashBytes(const void* data, size_t n, uint64_t h = kFnvOffset) {
  ByteHasher hasher(h);
  hasher.Add(data, n);
  return hasher.Finish();
}

inline std::string Hex64(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// The hash as 16 hex digits: the "config hash" results carry.
inline std::string HashHex(std::string_view s) {
  return Hex64(Fnv1a64(s));
}

}  // namespace g2p
