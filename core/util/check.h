// G2P_CHECK: precondition checks whose failure message prints the values involved (Drake-style).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace g2p {

// Thrown for every violated precondition; what() names the condition, the place and the values.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

template <typename T>
void AppendValue(std::ostringstream& os, const T& v) {
  if constexpr (
      requires {
        v.begin();
        v.end();
      } &&
      !requires { os << v; }) {
    os << '(';
    bool first = true;
    for (const auto& x : v) {
      os << (first ? "" : ",") << x;
      first = false;
    }
    os << ')';
  } else {
    os << v;
  }
}

template <typename... Args>
[[noreturn]] void CheckFailed(const char* cond, const char* file, int line, const char* names, const Args&... values) {
  std::ostringstream os;
  os << "check failed: " << cond << " at " << file << ":" << line;
  if constexpr (sizeof...(values) > 0) {
    os << " with [" << names << "] = [";
    int i = 0;
    ((os << (i++ ? "; " : ""), AppendValue(os, values)), ...);
    os << "]";
  }
  throw Error(os.str());
}

// Builds a message from streamable parts: Str("shape ", s, " expected ", e).
template <typename... Args>
std::string Str(const Args&... parts) {
  std::ostringstream os;
  (AppendValue(os, parts), ...);
  return os.str();
}

}  // namespace detail

using detail::Str;

}  // namespace g2p

#define G2P_CHECK(cond, ...)                                                                          \
  do {                                                                                                \
    if (!(cond)) [[unlikely]]                                                                         \
      ::g2p::detail::CheckFailed(#cond, __FILE__, __LINE__, #__VA_ARGS__ __VA_OPT__(, ) __VA_ARGS__); \
  } while (0)

// Fails with a ready-made message (for errors about user input: files, fields, options).
#define G2P_FAIL(...) throw ::g2p::Error(::g2p::Str(__VA_ARGS__))
