// Lookup by name in a static table (layouts, recipes, object kinds), failing as a Registry does:
// "unknown recipe 'x'; did you mean 'y'? Available: …".
#pragma once

#include <string>
#include <vector>

#include "core/util/registry.h"

namespace g2p {

// items: a range of things with a `name` member; what: "recipe", "object kind", ….
template <typename Range>
const auto& FindNamed(const Range& items, const std::string& name, const std::string& what) {
  std::vector<std::string> names;
  for (const auto& item : items) {
    if (item.name == name) return item;
    names.push_back(item.name);
  }
  FailUnknownName(what, name, names);
}

}  // namespace g2p
