// Writing and reading the results store.
#include "experiments/registry/store.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/io/atomic_file.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "core/util/registry.h"
#include "experiments/cli/version.h"

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);
}

const char* StateName(StageState s) {
  switch (s) {
    case StageState::kDone:
      return "done";
    case StageState::kFailed:
      return "failed";
    case StageState::kSkipped:
      return "skipped";
    default:
      return "pending";
  }
}

void Link(const std::string& target, const std::string& link) {
  std::error_code ec;
  fs::remove(link, ec);
  fs::create_directory_symlink(fs::relative(target, fs::path(link).parent_path()), link, ec);
}

// A store holds one view per experiment name. A run of that name with another configuration (a
// --set, an edited file) would overwrite the first's cells, and a grid of other cells would leave
// the first's folders behind beside the new index: the earlier view moves to NAME@ITS_CONFIG_HASH.
// Its links into stages/ are relative and at the same depth, so they still resolve there. Only
// the view moves: NAME/slurm holds the records (and the log paths) of every submission of NAME,
// queued jobs' included, whatever their configuration.
std::string KeepEarlierView(const fs::path& root, const std::string& config_hash) {
  const auto earlier = ReadJson((root / "experiment.json").string());
  if (!earlier.is_object() || earlier.value("config_hash", "") == config_hash) return "";
  const fs::path kept = root.string() + "@" + earlier.value("config_hash", "unknown");
  fs::create_directories(kept);
  // The index last, so a move cut short is completed by the next run. What kept holds of a view
  // of that configuration is older than root's and gives way.
  for (const char* part : {"cells", "report", "config.ini", "experiment.json"}) {
    if (!fs::exists(root / part)) continue;
    fs::remove_all(kept / part);
    fs::rename(root / part, kept / part);
  }
  return kept.filename().string();
}

}  // namespace

std::string WriteResults(const Experiment& e, const Plan& plan, const RunReport& report, const std::string& store) {
  const fs::path root = fs::path(store) / e.name;
  const std::string kept = KeepEarlierView(root, HashHex(e.resolved_ini));
  fs::create_directories(root);
  WriteTextAtomically((root / "config.ini").string(), e.resolved_ini);
  nlohmann::json cells = nlohmann::json::array();
  for (const Cell& c : plan.cells) {
    const Stage &train = plan.stages[c.train], &eval = plan.stages[c.eval];
    const StageState state = report.states[c.eval] == StageState::kDone      ? StageState::kDone
                             : report.states[c.train] == StageState::kFailed ? StageState::kFailed
                                                                             : report.states[c.eval];
    std::string error = report.errors[c.train].empty() ? report.errors[c.eval] : report.errors[c.train];
    nlohmann::json j = {{"task", c.task},
                        {"learner", c.learner},
                        {"variant", c.variant},
                        {"method", c.method},
                        {"ablation", c.ablation},
                        {"demos", c.demos},
                        {"seed", c.seed},
                        {"path", c.Path()},
                        {"status", StateName(state)},
                        {"train_stage", train.hash},
                        {"eval_stage", eval.hash}};
    if (!error.empty()) j["error"] = error;
    const fs::path dir = root / "cells" / c.Path();
    fs::create_directories(dir);
    nlohmann::json result = j;
    result["config_hash"] = train.hash;  // the training run's identity: its settings and its inputs'
    result["experiment_config_hash"] = HashHex(e.resolved_ini);
    if (state == StageState::kDone) {
      const auto t = ReadJson(StageDir(store, train) + "/result.json");
      const auto v = ReadJson(StageDir(store, eval) + "/result.json");
      if (v.is_object() && t.is_object()) {
        result["metrics"] = {{"success_rate", v["result"]["success_rate"]},
                             {"successes", v["result"]["successes"]},
                             {"rollouts", v["result"]["rollouts"]},
                             {"per_rollout", v["result"]["per_rollout"]},
                             {"final_loss", t["result"]["final_loss"]}};
        if (t["result"].contains("steps")) result["metrics"]["train_steps"] = t["result"]["steps"];
        result["git"] = t["git"];
        result["timings"] = {
            {"train_s", t["seconds"]}, {"eval_s", v["seconds"]}, {"train_samples_per_s", t["result"]["samples_per_s"]}};
        j["success_rate"] = v["result"]["success_rate"];
      }
      if (fs::exists(StageDir(store, train) + "/config.ini"))
        fs::copy_file(StageDir(store, train) + "/config.ini", dir / "config.ini", fs::copy_options::overwrite_existing);
      Link(StageDir(store, train), (dir / "train").string());
      Link(StageDir(store, eval), (dir / "eval").string());
    }
    WriteTextAtomically((dir / "result.json").string(), result.dump(2) + "\n");
    cells.push_back(j);
  }
  // An experiment-wide stage (Table V's analysis, the prior's evaluation): its state and result.
  const auto summary = [&](int i) {
    nlohmann::json j;
    if (i < 0) return j;
    j = {{"stage", plan.stages[i].hash}, {"status", StateName(report.states[i])}};
    if (!report.errors[i].empty()) j["error"] = report.errors[i];
    const auto r = ReadJson(StageDir(store, plan.stages[i]) + "/result.json");
    if (r.is_object()) j["result"] = r["result"];
    return j;
  };
  const nlohmann::json index = {{"name", e.name},
                                {"file", e.file},
                                {"table", e.table},
                                {"config_hash", HashHex(e.resolved_ini)},
                                {"git", cli::GitHash()},
                                {"rollouts", e.rollouts},
                                {"stages", plan.stages.size()},
                                {"failed", report.failed},
                                {"skipped", report.skipped},
                                {"analysis", summary(plan.analysis)},
                                {"prior", summary(plan.prior)},
                                {"cells", cells}};
  WriteTextAtomically((root / "experiment.json").string(), index.dump(2) + "\n");
  return kept;
}

std::vector<std::string> ListExperiments(const std::string& store) {
  std::vector<std::string> out;
  if (!fs::is_directory(store)) return out;
  for (const auto& e : fs::directory_iterator(store))
    if (fs::exists(e.path() / "experiment.json")) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// What the index's readers take without looking again: each field of the type the store writes.
void CheckIndexFields(const nlohmann::json& j, const std::string& path) {
  const auto require = [&](const nlohmann::json& o, const char* k, bool ok, const char* expected,
                           const std::string& at) {
    if (!ok) G2P_FAIL(path, ": ", at, "\"", k, "\" is ", o[k].type_name(), ", expected ", expected);
  };
  for (const char* k : {"name", "table", "config_hash", "git", "file"})
    if (j.contains(k)) require(j, k, j[k].is_string(), "a string", "");
  if (j.contains("rollouts")) require(j, "rollouts", j["rollouts"].is_number_unsigned(), "a count", "");
  for (const char* k : {"analysis", "prior"})
    if (j.contains(k)) require(j, k, j[k].is_object() || j[k].is_null(), "an object", "");
  for (size_t i = 0; i < j["cells"].size(); ++i) {
    const nlohmann::json& c = j["cells"][i];
    const std::string at = "cells[" + std::to_string(i) + "].";
    if (!c.is_object()) G2P_FAIL(path, ": cells[", i, "] is ", c.type_name(), ", expected an object");
    for (const char* k : {"task", "learner", "variant", "demos", "seed", "status", "path"})
      if (!c.contains(k)) G2P_FAIL(path, ": a cell has no \"", k, "\"");
    for (const char* k : {"task", "learner", "variant", "status", "path"})
      require(c, k, c[k].is_string(), "a string", at);
    for (const char* k : {"demos", "seed"}) require(c, k, c[k].is_number_unsigned(), "a count", at);
    if (c.contains("error")) require(c, "error", c["error"].is_string(), "a string", at);
    // A cell's folder lies under the experiment's: no absolute path, no "..".
    const fs::path cell = c["path"].get<std::string>();
    const bool inside = !cell.empty() && cell.is_relative() &&
                        std::none_of(cell.begin(), cell.end(), [](const fs::path& p) { return p == ".."; });
    if (!inside) G2P_FAIL(path, ": ", at, "path '", cell.string(), "', expected a folder under cells/");
  }
}

}  // namespace

nlohmann::json ReadExperimentIndex(const std::string& store, const std::string& name) {
  const std::string path = (fs::path(store) / name / "experiment.json").string();
  if (!fs::exists(path)) {
    FailUnknownName("experiment in " + store, name, ListExperiments(store));
  }
  const auto j = ReadJson(path);
  if (!j.is_object() || !j.contains("cells") || !j["cells"].is_array())
    G2P_FAIL(path,
             ": not an experiment index (expected a JSON object with a \"cells\" array; rerun g2p run to rewrite it)");
  CheckIndexFields(j, path);
  return j;
}

}  // namespace g2p::registry
