// Table V from recordings and demos files.
#include "experiments/pipeline/analysis_stage.h"

#include <mutex>

#include "core/data/analysis/diversity.h"
#include "core/data/analysis/tracking_quality.h"
#include "core/data/gameplay/affordance_labels.h"
#include "core/data/gameplay/grasp_intervals.h"
#include "core/data/io/demos.h"
#include "core/data/io/recording.h"
#include "core/parallel/parallel.h"

namespace g2p::pipeline {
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

GameplaySummary AnalyzeGameplay(const std::vector<std::string>& files, const std::function<void(int, int)>& progress) {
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
      if (progress) progress(++done, static_cast<int>(files.size()));
    }
  });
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

nlohmann::json DiversityJson(const Diversity& d) {
  return {{"approach_spread", d.approach_spread},
          {"unimodal_groups", d.unimodal_groups},
          {"groups", d.groups},
          {"small_groups", d.small_groups},
          {"occupancy_entropy", d.occupancy_entropy},
          {"contact_chain_length", d.chain_length}};
}

}  // namespace

nlohmann::json AnalyzeData(const std::vector<std::string>& files, const std::vector<std::string>& demo_files,
                           const std::function<void(int, int)>& progress) {
  const GameplaySummary g = AnalyzeGameplay(files, progress);
  int demos = 0;
  const DiversityInput demo_input = AnalyzeDemos(demo_files, &demos);
  const Diversity game = analysis::MeasureDiversity(g.diversity), demo = analysis::MeasureDiversity(demo_input);
  nlohmann::json j;
  j["gameplay"] = {
      {"recordings", files.size()},
      {"minutes", g.minutes},
      {"dropouts_per_s", g.tracking.dropouts_per_s()},
      {"lr_flip_percent", g.tracking.flip_percent()},
      {"hand_coverage_percent", g.tracking.coverage_percent()},
      {"contact_pck2_percent", g.contacts.labels > 0 ? nlohmann::json(100 * g.contacts.pck()) : nlohmann::json()},
      {"manual_labels", 0},
      {"diversity", DiversityJson(game)}};
  j["demos"] = {{"files", demo_files.size()}, {"demos", demos}, {"diversity", DiversityJson(demo)}};
  return j;
}

}  // namespace g2p::pipeline
