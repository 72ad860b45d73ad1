// The fuzzed readers of the experiments layer (see targets.h): the experiment file with its
// overlays and --set strings, a stage's result.json, the report's inputs (an experiment's index
// and a cell's result) and the feature cache's index. Where a reader takes several files, one
// fuzz input holds them all, separated by marker lines (PartsOf), so libFuzzer mutates each.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"
#include "core/util/check.h"
#include "experiments/registry/experiment.h"
#include "experiments/registry/stage_record.h"
#include "experiments/report/report.h"
#include "learners/affordance/feature_cache.h"
#include "tests/fuzz/targets.h"

namespace g2p::fuzz {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// The input cut at each line that is exactly `marker`: the first part, then one per marker.
std::vector<std::string> PartsOf(const std::string& bytes, const std::string& marker) {
  std::vector<std::string> parts(1);
  const std::string line = "\n" + marker + "\n";
  size_t from = 0;
  for (size_t at; (at = bytes.find(line, from)) != std::string::npos; from = at + line.size()) {
    parts.back() = bytes.substr(from, at - from + 1);
    parts.emplace_back();
  }
  parts.back() = bytes.substr(from);
  return parts;
}

std::string Joined(const std::vector<std::string>& parts, const std::string& marker) {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? "\n" + marker + "\n" : "") + parts[i];
  return out;
}

// A folder of the target's own beside the input's file, emptied for each input.
std::string FreshDir(const std::string& path, const std::string& name) {
  const fs::path dir = fs::path(path).parent_path() / (fs::path(path).stem().string() + "." + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// --- the experiment file: EXPERIMENT [#@overlay OVERLAY] [#@set KEY=VALUE]...
constexpr const char* kOverlay = "#@overlay";
constexpr const char* kSet = "#@set";

void ReadExperimentFile(const std::string& path) {
  const std::vector<std::string> with_sets = PartsOf(ReadBytes(path), kSet);
  std::vector<std::string> sets(with_sets.begin() + 1, with_sets.end());
  for (std::string& s : sets)
    while (!s.empty() && s.back() == '\n') s.pop_back();
  const std::vector<std::string> files = PartsOf(with_sets[0], kOverlay);
  const std::string dir = FreshDir(path, "experiment");
  std::vector<std::string> overlays;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string file = dir + "/" + (i ? "overlay" + std::to_string(i) : "experiment") + ".ini";
    WriteBytes(file, files[i]);
    if (i) overlays.push_back(file);
  }
  const registry::Experiment e = registry::LoadExperiment(dir + "/experiment.ini", overlays, sets);
  if (e.name.empty()) throw std::logic_error("loaded an experiment without a name");
}

void ExperimentSeeds(const std::string& dir) {
  // The project's own experiment files, one with an overlay and --set strings.
  for (const char* name : {"quick", "table3", "table4", "bc_floors", "tune_extract"}) {
    const std::string ini = ReadBytes(std::string(G2P_SOURCE_DIR) + "/experiments/configs/" + name + ".ini");
    WriteBytes(dir + "/" + name + ".ini", ini);
  }
  const std::string quick = ReadBytes(std::string(G2P_SOURCE_DIR) + "/experiments/configs/quick.ini");
  WriteBytes(dir + "/quick_overlay_sets.ini", Joined({quick, "[act]\nsteps = 3\n"}, kOverlay) + "\n" + kSet +
                                                  "\nexperiment.seeds=0,1\n" + kSet + "\nact.steps=5\n");
}

// --- a stage's result.json, as the runner inspects it before trusting a stage as done
const registry::Stage& InspectedStage() {
  static const registry::Stage s = [] {
    registry::Stage stage;
    stage.kind = "eval", stage.hash = "72da56b0aa027404";
    return stage;
  }();
  return s;
}

void ReadStageResult(const std::string& path) {
  const std::string dir = FreshDir(path, "stage");
  fs::copy_file(path, dir + "/result.json");
  std::string why;
  const registry::StageRecord r = registry::InspectStage(dir, InspectedStage(), &why);
  if (r == registry::StageRecord::kDamaged && why.find(dir) == std::string::npos)
    throw std::logic_error("a damaged stage's reason does not name its file: " + why);
}

json EvalResult() {  // as the runner writes an evaluation stage's result
  json per_rollout = json::array();
  for (int i = 0; i < 3; ++i)
    per_rollout.push_back({{"outcome", i ? "no_grasp" : "success"},
                           {"releases", i ? 0 : 1},
                           {"seed", 1000 + i},
                           {"steps", i ? 300 : 75},
                           {"success", i == 0}});
  return {{"success_rate", 1.0 / 3}, {"successes", 1}, {"rollouts", 3}, {"per_rollout", per_rollout}};
}

void StageResultSeeds(const std::string& dir) {
  const registry::Stage& s = InspectedStage();
  WriteBytes(dir + "/eval.json",
             json{{"stage", s.kind}, {"config_hash", s.hash}, {"seconds", 12.5}, {"result", EvalResult()}}.dump(2));
  WriteBytes(dir + "/other_kind.json",
             json{{"stage", "train"}, {"config_hash", s.hash}, {"result", {{"final_loss", 0.1}}}}.dump(2));
}

// --- the report's inputs: EXPERIMENT_JSON #@cell CELL_RESULT_JSON, one store of one cell
constexpr const char* kCell = "#@cell";
constexpr const char* kCellPath = "cheese_in_bowl/act/ours/n5/seed0";

void ReadReportInputs(const std::string& path) {
  const std::vector<std::string> parts = PartsOf(ReadBytes(path), kCell);
  const std::string store = FreshDir(path, "store"), cell = store + "/table/cells/" + kCellPath;
  fs::create_directories(cell);
  WriteBytes(store + "/table/experiment.json", parts[0]);
  if (parts.size() > 1) WriteBytes(cell + "/result.json", parts[1]);
  report::WriteReport(store, "table", store + "/report");
}

void ReportSeeds(const std::string& dir) {
  const json cell = {{"task", "cheese_in_bowl"},
                     {"learner", "act"},
                     {"variant", "ours"},
                     {"method", "ours"},
                     {"ablation", ""},
                     {"demos", 5},
                     {"seed", 0},
                     {"status", "done"},
                     {"path", kCellPath},
                     {"success_rate", 1.0 / 3},
                     {"train_stage", "b069aa6cd59062d3"},
                     {"eval_stage", "72da56b0aa027404"}};
  json pending = cell;
  pending["seed"] = 1, pending["status"] = "pending", pending["path"] = "cheese_in_bowl/act/ours/n5/seed1";
  const json index = {{"name", "table"},           {"table", "IV"}, {"config_hash", "8a7fa54228eb125b"},
                      {"git", "81efc893fd3b"},     {"rollouts", 3}, {"cells", {cell, pending}},
                      {"analysis", json::object()}};
  json result = cell;
  result["metrics"] = EvalResult();
  result["metrics"]["final_loss"] = 0.18, result["metrics"]["train_steps"] = 2000;
  WriteBytes(dir + "/one_cell.json", Joined({index.dump(2), result.dump(2)}, kCell));
  json no_table = index;
  no_table.erase("table");
  WriteBytes(dir + "/no_table.json", Joined({no_table.dump(), result.dump()}, kCell));
  // An experiment without a grid whose prior stage finished (pipeline/prior_stage.h).
  const json head = {{"game_pck2", 0.1},
                     {"game_pck4", 0.3},
                     {"game_pck8", 0.6},
                     {"tasks_pck2", 0.05},
                     {"tasks_pck4", 0.2},
                     {"tasks_pck8", 0.5},
                     {"k", 3},
                     {"game_topk_pck8", 0.8},
                     {"tasks_topk_pck8", 0.7},
                     {"subgoal_position_error_m", 0.2},
                     {"subgoal_rotation_error_deg", 9.0}};
  const json centre = {{"game_pck2", 0.2},  {"game_pck4", 0.5},  {"game_pck8", 0.8},
                       {"tasks_pck2", 0.0}, {"tasks_pck4", 0.0}, {"tasks_pck8", 0.3}};
  json prior = {{"name", "table"},       {"table", ""},    {"config_hash", "51445542cac2a925"},
                {"git", "870ac4f9c291"}, {"rollouts", 50}, {"cells", json::array()},
                {"analysis", nullptr}};
  prior["prior"] = {{"stage", "0123456789abcdef"}, {"status", "done"}};
  prior["prior"]["result"] = {{"order", {"pre-trained, DR", "image centre"}},
                              {"rows", {{"pre-trained, DR", head}, {"image centre", centre}}},
                              {"samples", {{"game_val", 177}, {"tasks", 22}}}};
  WriteBytes(dir + "/prior.json", prior.dump(2));
}

// --- the feature cache's index.json, over a cache holding one real shard
void WriteSeedCache(const std::string& dir) {
  affordance::CacheIndex index;
  index.backbone = "embedded", index.channels = 2, index.grid = 4;
  index.settings = R"({"kind":"gameplay"})";
  index.episodes = {"rec_a", "rec_b"};
  Tensor features = Tensor::Empty({3, 2, 4, 4}), targets = Tensor::Zeros({3, affordance::kTargetColumns});
  for (int64_t i = 0; i < features.numel(); ++i) features.data()[i] = 0.01f * static_cast<float>(i);
  for (int64_t r = 0; r < 3; ++r) targets.data()[r * affordance::kTargetColumns + affordance::kEpisode] = r % 2;
  fs::create_directories(dir);
  affordance::AppendShard(dir, index, "rec_a/0", features, targets);
  index.complete = true;
  affordance::WriteCacheIndex(dir, index);
}

void ReadCacheIndexFile(const std::string& path) {
  // The shard is written once per process: only the index changes from input to input.
  static const std::string dir = [&] {
    const std::string d = FreshDir(path, "cache");
    WriteSeedCache(d);
    return d;
  }();
  fs::copy_file(path, dir + "/index.json", fs::copy_options::overwrite_existing);
  affordance::CacheKind(dir);
  const affordance::CachedSet set = affordance::LoadCache(dir);
  if (set.features.rows() != set.targets.size(0)) throw std::logic_error("features and targets disagree on rows");
}

void CacheIndexSeeds(const std::string& dir) {
  const std::string cache = dir + "/cache.tmp";
  WriteSeedCache(cache);
  fs::copy_file(cache + "/index.json", dir + "/index.json");
  fs::remove_all(cache);
}

}  // namespace

std::vector<Target> ExperimentTargets() {
  return {{"experiment", "ini", ReadExperimentFile, ExperimentSeeds},
          {"stage_result", "json", ReadStageResult, StageResultSeeds},
          {"report", "json", ReadReportInputs, ReportSeeds},
          {"cache_index", "json", ReadCacheIndexFile, CacheIndexSeeds}};
}

}  // namespace g2p::fuzz
