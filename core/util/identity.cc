#include "core/util/identity.h"

#include <functional>

#include "core/util/config.h"

namespace g2p {

std::string CanonicalOfJson(const nlohmann::json& identity) {
  std::string text;
  const std::function<void(const std::string&, const nlohmann::json&)> add = [&](const std::string& key,
                                                                                 const nlohmann::json& j) {
    if (j.is_object() && !j.empty()) {
      for (const auto& [k, v] : j.items()) add(key.empty() ? k : key + "." + k, v);
      return;
    }
    text +=
        (key.empty() ? std::string("(value)") : key) + "=" + (j.is_string() ? j.get<std::string>() : j.dump()) + "\n";
  };
  add("", identity);
  return text;
}

std::vector<std::string> JsonIdentityDifferences(const nlohmann::json& here, const nlohmann::json& there) {
  return CanonicalDifferences(CanonicalOfJson(here), CanonicalOfJson(there));
}

}  // namespace g2p
