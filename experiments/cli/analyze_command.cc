// `g2p analyze`: the paper's Table V on our data. (a) label quality of the gameplay stream
// (dropouts, flips, coverage, contact PCK@2 against /truth, manual labels) and (b) behavioural
// diversity of gameplay beside the task replicas' scripted demos, with the paper's figures as a
// reference column (the replicas are not LIBERO; the comparison is of shape, not of values).
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include <algorithm>

#include "core/data/analysis/diversity.h"
#include "core/data/analysis/first_close.h"
#include "core/data/analysis/tracking_quality.h"
#include "core/data/gameplay/affordance_labels.h"
#include "core/data/gameplay/grasp_intervals.h"
#include "core/io/atomic_file.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/pipeline/analysis_stage.h"

namespace g2p::cli {
namespace {

std::string Groups(const nlohmann::json& d) {
  return std::to_string(d["unimodal_groups"].get<int>()) + "/" + std::to_string(d["groups"].get<int>());
}

struct AnalyzeArgs {
  std::vector<std::string> files, demos;
  bool json = false, first_close = false;
  std::optional<int> object;
};

void DeclareAnalyze(OptionBinder& o, AnalyzeArgs& a) {
  o.Repeated("files", &a.files, "gameplay recordings (with --first-close: demos files)")
      .Repeated("demos", &a.demos, "robomimic-layout demos files")
      .Flag("json", &a.json, "print JSON instead of the table")
      .Flag("first-close", &a.first_close,
            "FILES are demos files (scripted demos, or rollouts `g2p eval --record` wrote): where the hand was at "
            "each one's first close command, against where the object stood at the first step")
      .Maybe("object", &a.object,
             "with --first-close: the object's index in `states` (default: the one nearest the hand at most closes)")
      .Positional("files", -1);
}

// --first-close: per file, each demo's close and the summary (analysis/first_close.h).
int RunFirstClose(const AnalyzeArgs& a) {
  if (!a.demos.empty()) throw UsageError("analyze --first-close reads FILES as demos files; --demos is for Table V");
  if (a.files.empty()) throw UsageError("analyze --first-close needs demos files");
  RefuseRepeatedInputs(a.files);
  nlohmann::json out = nlohmann::json::array();
  for (const std::string& path : a.files) {
    const DemosFile f = ReadDemos(path, /*images=*/false);
    if (f.demos.empty()) G2P_FAIL(path, ": holds no demos");
    const int object = a.object ? *a.object : analysis::NearestObjectAtClose(f.demos, path);
    std::vector<std::optional<analysis::CloseEvent>> events;
    nlohmann::json per = nlohmann::json::array();
    int successes = 0;
    for (size_t i = 0; i < f.demos.size(); ++i) {
      const Demo& d = f.demos[i];
      const bool success = std::any_of(d.rewards.begin(), d.rewards.end(), [](double r) { return r > 0; });
      successes += success;
      events.push_back(analysis::FirstClose(d, object, Str(path, " demo_", i)));
      per.push_back({{"demo", i},
                     {"success", success},
                     {"first_close", events.back() ? analysis::ToJson(*events.back()) : nlohmann::json(nullptr)}});
      if (!a.json && events.back()) {
        const analysis::CloseRow r = analysis::Describe(*events.back());
        std::printf(
            "%s demo_%zu: close at step %d, offset [%+.0f %+.0f %+.0f] mm, yaw to object %+.0f°, turned %+.0f°, %s\n",
            path.c_str(), i, r.step, r.offset_mm[0], r.offset_mm[1], r.offset_mm[2], r.yaw_to_object, r.turned,
            success ? "success" : "failure");
      } else if (!a.json) {
        std::printf("%s demo_%zu: never closed\n", path.c_str(), i);
      }
    }
    const analysis::CloseSummary s = analysis::Summarise(events);
    if (!a.json)
      std::printf("%s: object %d, %d succeeded; %s\n", path.c_str(), object, successes,
                  analysis::SummaryText(s).c_str());
    out.push_back({{"file", path}, {"object", object}, {"demos", per}, {"summary", analysis::ToJson(s)}});
  }
  if (a.json) std::cout << out.dump(2) << "\n";
  return 0;
}

int RunAnalyze(const AnalyzeArgs& a, const GivenOptions&) {
  if (a.first_close) return RunFirstClose(a);
  const auto& files = a.files;
  const auto& demo_files = a.demos;
  if (files.empty() && demo_files.empty()) throw UsageError("analyze needs recordings, --demos files, or both");
  RefuseRepeatedInputs(files);
  RefuseRepeatedInputs(demo_files);
  const nlohmann::json j = pipeline::AnalyzeData(files, demo_files, [](int done, int total) {
    ShowProgress(Str("analyze: ", done, "/", total, " recordings"));
    if (done == total) EndProgress();
  });
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  const nlohmann::json &g = j["gameplay"], &game = g["diversity"], &demo = j["demos"]["diversity"];
  const int demos = j["demos"]["demos"];
  const bool have_truth = !g["contact_pck2_percent"].is_null();
  std::printf("Table V (a) label quality    gameplay (%zu recordings, %.0f min)   paper: ours / human video\n",
              files.size(), g["minutes"].get<double>());
  std::printf("  signal dropouts /s         %8.3f                              0.05 / 0.48\n",
              g["dropouts_per_s"].get<double>());
  std::printf("  L/R label flips            %7.1f%%                              0.0%% / 3.4%%\n",
              g["lr_flip_percent"].get<double>());
  std::printf("  hand coverage              %7.1f%%                              98.8%% / 91.7%%\n",
              g["hand_coverage_percent"].get<double>());
  if (have_truth)
    std::printf("  contact PCK@2              %7.1f%%                              100%% / 97.5%%\n",
                g["contact_pck2_percent"].get<double>());
  else
    std::printf("  contact PCK@2                   n/a (no /truth)                100%% / 97.5%%\n");
  std::printf("  manual labels              %8d                              0 / 89,977\n\n", 0);
  // A column with no data prints a dash, not a zero that reads like a measurement.
  auto cell = [](bool have, const std::string& v) {
    return have ? v : std::string("-");
  };
  auto num = [](double v, int decimals) {
    return Str(std::fixed, std::setprecision(decimals), v);
  };
  const bool have_game = !files.empty(), have_demos = demos > 0;
  std::printf("Table V (b) diversity        gameplay   scripted demos (%d)   paper: ours / LIBERO-Goal\n", demos);
  const auto row = [&](const char* name, const std::string& a, const std::string& b, const char* paper) {
    std::printf("  %-26s %8s   %8s              %s\n", name, a.c_str(), b.c_str(), paper);
  };
  row("approach spread", cell(have_game, num(game["approach_spread"].get<double>(), 3)),
      cell(have_demos, num(demo["approach_spread"].get<double>(), 3)), "0.801 / 0.353");
  row("unimodal groups", cell(have_game, Groups(game)), cell(have_demos, Groups(demo)), "0/11 / 5/10");
  row("occupancy entropy", cell(have_game, num(game["occupancy_entropy"].get<double>(), 3)),
      cell(have_demos, num(demo["occupancy_entropy"].get<double>(), 3)), "0.81 / 0.28");
  row("contact chain length", cell(have_game, num(game["contact_chain_length"].get<double>(), 2)),
      cell(have_demos, num(demo["contact_chain_length"].get<double>(), 2)), "17.7 / 0.98");
  if (game["small_groups"].get<int>() + demo["small_groups"].get<int>() > 0)
    std::printf("  (groups with fewer than %d approaches are not counted: gameplay %d, demos %d)\n",
                analysis::kMinApproachesPerGroup, game["small_groups"].get<int>(), demo["small_groups"].get<int>());
  return 0;
}

}  // namespace

Command AnalyzeCommand() {
  return BoundCommand<AnalyzeArgs>(
      "analyze", "Table V: label quality and behavioural diversity of gameplay, beside scripted robot demos",
      DeclareAnalyze, RunAnalyze);
}

G2P_REGISTER_COMMANDS(AnalyzeCommand);

}  // namespace g2p::cli
