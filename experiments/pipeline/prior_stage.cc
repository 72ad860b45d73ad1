#include "experiments/pipeline/prior_stage.h"

#include <cstdio>

#include "core/random/rng.h"
#include "core/util/check.h"
#include "experiments/affordance/cache_frames.h"
#include "experiments/affordance/features_builder.h"
#include "experiments/affordance/overlays.h"
#include "learners/affordance/evaluate.h"
#include "learners/affordance/feature_cache.h"
#include "learners/affordance/heads.h"
#include "learners/affordance/pretrain.h"

namespace g2p::pipeline {
namespace {

using affordance::AffordanceHeads;
using affordance::AffordanceMetrics;
using affordance::CachedSet;

bool IsBaseline(const std::string& row) {
  return row == "image centre" || row == "object centroid";
}

// The heads' metrics on `rows` of a cache, with the nearest-object-centroid distances of the
// same frames when the cache's sources still have them (its PCK is then NearestObjectBaseline's).
AffordanceMetrics ScoredWithObjects(const AffordanceHeads& heads, const CachedSet& set, const std::string& cache_dir,
                                    const std::vector<int64_t>& rows) {
  const affordance::CacheScores scores = affordance::ScoreCacheRows(heads, cache_dir, set, rows);
  if (!scores.object_unavailable.empty())
    std::fprintf(stderr, "object-centroid baseline of %s not available: %s\n", cache_dir.c_str(),
                 scores.object_unavailable.c_str());
  return affordance::Summarise(scores.rows);
}

struct Row {
  std::string name;
  AffordanceMetrics game, tasks;
};

struct Sets {
  const CachedSet &game, &tasks;
  std::string game_dir, tasks_dir;
  std::vector<int64_t> game_rows, task_rows;
};

std::vector<Row> EvaluationRows(const AffordanceHeads& dr, const AffordanceHeads& plain, const AffordanceHeads& random,
                                const Sets& s) {
  const auto plainly = [&](const AffordanceHeads& h, const CachedSet& set, const std::vector<int64_t>& rows) {
    return affordance::Evaluate(h, set.features, set.targets, rows);
  };
  std::vector<Row> rows = {
      {"pre-trained, DR", ScoredWithObjects(dr, s.game, s.game_dir, s.game_rows),
       ScoredWithObjects(dr, s.tasks, s.tasks_dir, s.task_rows)},
      {"pre-trained, no DR", plainly(plain, s.game, s.game_rows), plainly(plain, s.tasks, s.task_rows)},
      {"random init", plainly(random, s.game, s.game_rows), plainly(random, s.tasks, s.task_rows)}};
  rows.push_back({"image centre", affordance::CentreBaseline(rows[0].game), affordance::CentreBaseline(rows[0].tasks)});
  // What finding the object alone reaches (over the rows whose frames have object centroids).
  if (rows[0].game.object_rows > 0 && rows[0].tasks.object_rows > 0)
    rows.push_back({"object centroid", affordance::NearestObjectBaseline(rows[0].game),
                    affordance::NearestObjectBaseline(rows[0].tasks)});
  return rows;
}

nlohmann::json RowJson(const Row& r) {
  nlohmann::json j = {{"game_pck2", r.game.pck2},   {"game_pck4", r.game.pck4},   {"game_pck8", r.game.pck8},
                      {"tasks_pck2", r.tasks.pck2}, {"tasks_pck4", r.tasks.pck4}, {"tasks_pck8", r.tasks.pck8}};
  if (!IsBaseline(r.name)) {  // a baseline is one point: no peaks, no sub-goal
    j["k"] = r.tasks.k, j["game_topk_pck8"] = r.game.topk_pck8, j["tasks_topk_pck8"] = r.tasks.topk_pck8;
    j["subgoal_position_error_m"] = r.game.position_error_m;
    j["subgoal_rotation_error_deg"] = r.game.rotation_error_deg;
  }
  return j;
}

std::string TableOf(const nlohmann::json& result) {
  const auto pct = [](const nlohmann::json& row, const char* key) {
    char b[16];
    std::snprintf(b, sizeof b, "%.1f", 100 * row.value(key, 0.0));
    return std::string(b);
  };
  const nlohmann::json samples = result.value("samples", nlohmann::json::object());
  std::string md = Str("Contact PCK (% of rows within 2, 4 and 8 of 64 cells) on ", samples.value("game_val", 0),
                       " held-out game rows and ", samples.value("tasks", 0),
                       " task-replica rows; the heads' sub-goal error on the game rows.\n\n"
                       "| predictor | game @2 | @4 | @8 | tasks @2 | @4 | @8 | sub-goal position | rotation |\n"
                       "|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& name : result.at("order")) {
    const nlohmann::json& r = result.at("rows").at(name.get<std::string>());
    std::string subgoal = "– | –";
    if (r.contains("subgoal_position_error_m")) {
      char b[48];
      std::snprintf(b, sizeof b, "%.0f mm | %.1f°", 1000 * r.at("subgoal_position_error_m").get<double>(),
                    r.at("subgoal_rotation_error_deg").get<double>());
      subgoal = b;
    }
    md += Str("| ", name.get<std::string>(), " | ", pct(r, "game_pck2"), " | ", pct(r, "game_pck4"), " | ",
              pct(r, "game_pck8"), " | ", pct(r, "tasks_pck2"), " | ", pct(r, "tasks_pck4"), " | ",
              pct(r, "tasks_pck8"), " | ", subgoal, " |\n");
  }
  if (result.at("order").back() != "object centroid")
    md += "\nThe object-centroid bound is not available: the frames' sources have no object centroids.\n";
  return md;
}

}  // namespace

nlohmann::json EvaluatePrior(const Backbone& backbone, const PriorInputs& in) {
  const CachedSet game = affordance::LoadCache(in.game_cache);
  affordance::DemoFeatureOptions o;
  o.demos = in.task_demos;
  o.out = in.out + "/features_tasks";
  affordance::BuildDemoFeatures(backbone, o);
  const CachedSet tasks = affordance::LoadCache(o.out);
  Sets s{game, tasks, in.game_cache, o.out, {}, {}};
  std::vector<int64_t> train;
  affordance::SplitByEpisode(game, in.val_fraction, &train, &s.game_rows);
  for (int64_t i = 0; i < tasks.targets.size(0); ++i) s.task_rows.push_back(i);
  Rng init(in.seed, 1), other(in.seed + 1, 1);
  AffordanceHeads dr(backbone.channels(), init), plain(backbone.channels(), init), random(backbone.channels(), other);
  affordance::LoadHeads(dr, in.heads_dr);
  affordance::LoadHeads(plain, in.heads_plain);
  nlohmann::json result = {{"order", nlohmann::json::array()},
                           {"samples", {{"game_val", s.game_rows.size()}, {"tasks", s.task_rows.size()}}}};
  for (const Row& r : EvaluationRows(dr, plain, random, s)) {
    result["order"].push_back(r.name);
    result["rows"][r.name] = RowJson(r);
  }
  const std::string pictures = in.out + "/overlays";
  result["overlays"] = {{"game", affordance::WriteOverlays(dr, game, s.game_rows, in.game_cache, pictures, "game", 6,
                                                           affordance::kReadoutPeaks)},
                        {"tasks", affordance::WriteOverlays(dr, tasks, s.task_rows, o.out, pictures, "tasks", 6,
                                                            affordance::kReadoutPeaks)}};
  return result;
}

std::string PriorMarkdown(const nlohmann::json& result) {
  // A report reads results from a store anyone may have edited: each field is checked as read.
  const auto fail = [](const std::string& what) -> std::string {
    G2P_FAIL("the prior stage's result: ", what);
  };
  if (!result.is_object() || !result.contains("order") || !result.at("order").is_array() || result.at("order").empty())
    return fail("no non-empty \"order\" of rows");
  if (!result.contains("rows") || !result.at("rows").is_object()) return fail("no \"rows\" object");
  for (const auto& name : result.at("order"))
    if (!name.is_string() || !result.at("rows").contains(name.get<std::string>()) ||
        !result.at("rows").at(name.get<std::string>()).is_object())
      return fail("the order names " + name.dump() + ", which is no row");
  try {
    return TableOf(result);
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("a field of another type: ") + e.what());
  }
}

}  // namespace g2p::pipeline
