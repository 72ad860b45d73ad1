// Small text helpers shared across the code base.
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace g2p {

// `s` cut at every `sep`, empty parts kept ("a,,b" → a, "", b; a trailing separator adds none).
inline std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string part; std::getline(in, part, sep);) out.push_back(part);
  return out;
}

}  // namespace g2p
