// Step logs.
#include "core/io/step_log.h"

#include <nlohmann/json.hpp>
#include <vector>

#include "core/util/check.h"

namespace g2p {

std::ofstream OpenStepLog(const std::string& path, int64_t start) {
  std::vector<std::string> kept;
  if (start > 0) {
    std::ifstream in(path);
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_object() && j.value("step", int64_t{0}) <= start) kept.push_back(line);
    }
  }
  std::ofstream out(path, std::ios::trunc);
  if (!out) G2P_FAIL(path, ": cannot be written");
  for (const auto& line : kept) out << line << "\n";
  return out;
}

}  // namespace g2p
