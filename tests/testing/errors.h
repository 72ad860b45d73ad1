// The message of what f throws, or "" if it throws nothing: for tests of error messages.
#pragma once

#include <exception>
#include <functional>
#include <string>

namespace g2p::testing {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace g2p::testing
