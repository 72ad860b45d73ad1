// When a stage counts as done.
#include "experiments/registry/stage_record.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/util/check.h"

namespace g2p::registry {

namespace fs = std::filesystem;

StageRecord InspectStage(const std::string& dir, const Stage& s, std::string* why) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return StageRecord::kAbsent;
  const std::string path = (fs::path(dir) / "result.json").string();
  const auto damaged = [&](const std::string& what) {
    if (why) *why = path + ": " + what;
    return StageRecord::kDamaged;
  };
  std::ifstream in(path);
  if (!in) return damaged("missing (the stage's folder is there, its result is not)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return damaged("not a JSON object (truncated or overwritten?)");
  for (const char* k : {"stage", "config_hash", "result"})
    if (!j.contains(k)) return damaged(std::string("has no \"") + k + "\"");
  if (!j["stage"].is_string() || j["stage"].get<std::string>() != s.kind)
    return damaged("names stage kind " + j["stage"].dump() + ", expected \"" + s.kind + "\"");
  if (!j["config_hash"].is_string() || j["config_hash"].get<std::string>() != s.hash)
    return damaged("names config " + j["config_hash"].dump() + ", expected \"" + s.hash + "\"");
  if (!j["result"].is_object()) return damaged("its \"result\" is not an object");
  return StageRecord::kDone;
}

void SetAsideDamaged(const std::string& dir, const std::string& why, std::ostream& out) {
  const std::string aside = dir + ".damaged";
  std::error_code ec;
  fs::remove_all(aside, ec);
  fs::rename(dir, aside, ec);
  if (ec) G2P_FAIL(why, "; cannot move the damaged stage aside to ", aside, ": ", ec.message());
  out << "g2p run: " << why << ": redoing the stage (the damaged folder is kept as " << aside << ")\n";
}

}  // namespace g2p::registry
