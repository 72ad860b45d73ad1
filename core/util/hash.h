// FNV-1a, 64 bits: a stable hash of text (configurations, episode names) that does not change
// between runs, platforms or library versions, unlike std::hash.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace g2p {

inline uint64_t Fnv1a64(std::string_view s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The hash as 16 hex digits: the "config hash" results carry.
inline std::string HashHex(std::string_view s) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(Fnv1a64(s)));
  return buf;
}

}  // namespace g2p
