// Lookup by name in a table, failing with the table's names: "unknown recipe 'x'. Available: …".
#pragma once

#include <string>

#include "core/util/check.h"

namespace g2p {

// items: a range of things with a `name` member; what: "recipe", "object kind", …; context:
// prefixes the message ("layout 'galley' has no region 'x'" uses FindNamedIn).
template <typename Range>
const auto& FindNamed(const Range& items, const std::string& name, const std::string& what) {
  std::string names;
  for (const auto& item : items) {
    if (item.name == name) return item;
    names += (names.empty() ? "" : ", ") + item.name;
  }
  G2P_FAIL("unknown ", what, " '", name, "'. Available: ", names, ".");
}

}  // namespace g2p
