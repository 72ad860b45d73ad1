// `g2p analyze`: the paper's Table V on our data. (a) label quality of the gameplay stream
// (dropouts, flips, coverage, contact PCK@2 against /truth, manual labels) and (b) behavioural
// diversity of gameplay beside the task replicas' scripted demos, with the paper's figures as a
// reference column (the replicas are not LIBERO; the comparison is of shape, not of values).
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/analysis/diversity.h"
#include "core/analysis/tracking_quality.h"
#include "core/gameplay/affordance_labels.h"
#include "core/gameplay/grasp_intervals.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "experiments/cli/command.h"

namespace g2p::cli {
namespace {

using analysis::Diversity;
using analysis::DiversityInput;
using analysis::TrackingCounts;

struct GameplaySummary {
  TrackingCounts tracking;
  ContactScores contacts;
  DiversityInput diversity;
  double minutes = 0;
};

GameplaySummary AnalyzeGameplay(const std::vector<std::string>& files) {
  std::vector<GameplaySummary> per(files.size());
  std::mutex print;
  int done = 0;
  ParallelFor(static_cast<int64_t>(files.size()), 1, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      const Recording r = ReadRecording(files[i]);
      Labels labels;
      labels.recordings.push_back(files[i]);
      AppendLabels(r, 0, DetectGraspIntervals(r, GraspConfig{}), labels);
      per[i].tracking = analysis::MeasureTracking(r);
      if (!r.true_contacts.empty()) per[i].contacts = ScoreContacts(r, 0, labels);
      per[i].diversity = analysis::GameplayDiversity(r, 0, labels);
      per[i].minutes = r.frames() / r.fps / 60.0;
      std::lock_guard<std::mutex> lock(print);
      std::cerr << "\ranalyze: " << ++done << "/" << files.size() << " recordings" << std::flush;
    }
  });
  if (!files.empty()) std::cerr << "\n";
  GameplaySummary all;
  for (const GameplaySummary& s : per) {
    all.tracking.Add(s.tracking);
    all.contacts.labels += s.contacts.labels;
    all.contacts.hits += s.contacts.hits;
    all.diversity.Add(s.diversity);
    all.minutes += s.minutes;
  }
  return all;
}

DiversityInput AnalyzeDemos(const std::vector<std::string>& files, int* demos) {
  DiversityInput all;
  for (const std::string& f : files) {
    const DemosFile d = ReadDemos(f, /*images=*/false);
    const auto args = nlohmann::json::parse(d.env_args, nullptr, /*allow_exceptions=*/false);
    const std::string task = args.is_object() && args.contains("task") ? args["task"].get<std::string>() : f;
    all.Add(analysis::DemosDiversity(d, task));
    *demos += static_cast<int>(d.demos.size());
  }
  return all;
}

std::string Groups(const Diversity& d) {
  return std::to_string(d.unimodal_groups) + "/" + std::to_string(d.groups);
}

nlohmann::json DiversityJson(const Diversity& d) {
  return {{"approach_spread", d.approach_spread},
          {"unimodal_groups", d.unimodal_groups},
          {"groups", d.groups},
          {"small_groups", d.small_groups},
          {"occupancy_entropy", d.occupancy_entropy},
          {"contact_chain_length", d.chain_length}};
}

int RunAnalyze(const po::variables_map& vm) {
  const auto files = vm.count("files") ? vm["files"].as<std::vector<std::string>>() : std::vector<std::string>{};
  const auto demo_files = vm.count("demos") ? vm["demos"].as<std::vector<std::string>>() : std::vector<std::string>{};
  if (files.empty() && demo_files.empty()) throw UsageError("analyze needs recordings, --demos files, or both");
  const GameplaySummary g = AnalyzeGameplay(files);
  int demos = 0;
  const DiversityInput demo_input = AnalyzeDemos(demo_files, &demos);
  const Diversity game = analysis::MeasureDiversity(g.diversity), demo = analysis::MeasureDiversity(demo_input);
  const bool have_truth = g.contacts.labels > 0;

  if (vm.count("json")) {
    nlohmann::json j;
    j["gameplay"] = {{"recordings", files.size()},
                     {"minutes", g.minutes},
                     {"dropouts_per_s", g.tracking.dropouts_per_s()},
                     {"lr_flip_percent", g.tracking.flip_percent()},
                     {"hand_coverage_percent", g.tracking.coverage_percent()},
                     {"contact_pck2_percent", have_truth ? nlohmann::json(100 * g.contacts.pck()) : nlohmann::json()},
                     {"manual_labels", 0},
                     {"diversity", DiversityJson(game)}};
    j["demos"] = {{"files", demo_files.size()}, {"demos", demos}, {"diversity", DiversityJson(demo)}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("Table V (a) label quality    gameplay (%zu recordings, %.0f min)   paper: ours / human video\n",
              files.size(), g.minutes);
  std::printf("  signal dropouts /s         %8.3f                              0.05 / 0.48\n",
              g.tracking.dropouts_per_s());
  std::printf("  L/R label flips            %7.1f%%                              0.0%% / 3.4%%\n",
              g.tracking.flip_percent());
  std::printf("  hand coverage              %7.1f%%                              98.8%% / 91.7%%\n",
              g.tracking.coverage_percent());
  if (have_truth)
    std::printf("  contact PCK@2              %7.1f%%                              100%% / 97.5%%\n",
                100 * g.contacts.pck());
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
  row("approach spread", cell(have_game, num(game.approach_spread, 3)), cell(have_demos, num(demo.approach_spread, 3)),
      "0.801 / 0.353");
  row("unimodal groups", cell(have_game, Groups(game)), cell(have_demos, Groups(demo)), "0/11 / 5/10");
  row("occupancy entropy", cell(have_game, num(game.occupancy_entropy, 3)),
      cell(have_demos, num(demo.occupancy_entropy, 3)), "0.81 / 0.28");
  row("contact chain length", cell(have_game, num(game.chain_length, 2)), cell(have_demos, num(demo.chain_length, 2)),
      "17.7 / 0.98");
  if (game.small_groups + demo.small_groups > 0)
    std::printf("  (groups with fewer than %d approaches are not counted: gameplay %d, demos %d)\n",
                analysis::kMinApproachesPerGroup, game.small_groups, demo.small_groups);
  return 0;
}

}  // namespace

Command AnalyzeCommand() {
  return {"analyze", "Table V: label quality and behavioural diversity of gameplay, beside scripted robot demos",
          [](po::options_description& d, po::positional_options_description& p) {
            d.add_options()("files", po::value<std::vector<std::string>>()->multitoken(), "gameplay recordings")(
                "demos", po::value<std::vector<std::string>>()->multitoken(), "robomimic-layout demos files")(
                "json", "print JSON instead of the table");
            p.add("files", -1);
          },
          RunAnalyze};
}

G2P_REGISTER_COMMANDS(AnalyzeCommand);

}  // namespace g2p::cli
