// `g2p extract`: grasp intervals, Eq. 1 contact labels and Eq. 2 sub-goals from recordings into
// one g2p.labels/1 file, with a summary of what every rule kept and rejected and, where the
// recordings carry simulator truth, how good the labels are.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/gameplay/label_quality.h"
#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/parallel/parallel.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/pipeline/stages.h"

namespace g2p::cli {
namespace {

struct ExtractArgs {
  std::string out, thresholds = "bimodal";
  std::vector<std::string> files;
  bool raw_palms = false, ignore_game_grasps = false;
};

void DeclareExtract(OptionBinder& o, ExtractArgs& a) {
  o.Required("out", &a.out, "labels file to write")
      .Required("files", &a.files, "recordings")
      .Add("thresholds", &a.thresholds,
           "curl thresholds: bimodal (35%/55% between the open and closed modes) or percentile (the paper's "
           "35th/55th percentiles; see docs/labels.md)")
      .Flag("raw-palms", &a.raw_palms,
            "use the tracked palm joint in Eq. 1/2 as it is, without the Ceres refinement of the palm poses (which "
            "halves the sub-goals' rotation error on the replica, see docs/labels.md)")
      .Flag("ignore-game-grasps", &a.ignore_game_grasps,
            "keep closures the game logged no grasp for (the finger-curl rules alone, as for recordings without "
            "/events)")
      .Positional("files", -1);
}

int RunExtract(const ExtractArgs& a, const GivenOptions&) {
  const std::vector<std::string>& files = a.files;
  RefuseOverwritingInputs({a.out}, files);
  RefuseRepeatedInputs(files);
  const OutputLock lock = FileOutput(a.out, "out");
  GraspConfig config;
  config.require_game_grasp = !a.ignore_game_grasps;
  const std::string& mode = a.thresholds;
  if (mode == "percentile") {
    config.thresholds = GraspConfig::Thresholds::kPercentile;
  } else if (mode != "bimodal") {
    throw UsageError("--thresholds must be bimodal (the default) or percentile (the paper's literal rule), got '" +
                     mode + "'");
  }
  const pipeline::ExtractResult x = pipeline::Extract(files, config, !a.raw_palms, [](int done, int total) {
    ShowProgress(Str("extract: ", done, "/", total, " recordings"));
  });
  EndProgress();
  const Labels& labels = x.labels;
  const GraspRuleCounts& total = x.counts;
  const IntervalScores& scores = x.intervals;
  const ContactScores& contacts = x.contacts;
  const SubgoalErrors& subgoals = x.subgoals;
  WriteLabels(a.out, labels);
  int valid = 0;
  for (const auto& f : labels.frames) valid += f.valid;
  std::printf("thresholds: %s\n", mode.c_str());
  std::printf(
      "candidates %d: %d reappeared closed after a dropout, %d the game saw grasp nothing, %d too short (<%d frames), "
      "%d with <%.0f cm pre-contact motion, %d without a still keypoint\n",
      total.candidates, total.resumed_closed, total.no_game_grasp, total.too_short, config.min_frames, total.low_motion,
      config.min_precontact_m * 100, total.no_keypoint);
  std::printf("kept %d grasps (%d truncated at %.0f s, %d ended by a dropout), %zu labelled frames (%d valid)\n",
              total.kept, total.truncated, config.max_seconds, total.cut_by_dropout, labels.frames.size(), valid);
  if (scores.truth > 0)
    std::printf("against /truth: interval recall %.3f, precision %.3f; contact PCK@2 %.1f%% of %d lookback labels\n",
                scores.recall(), scores.precision(), 100 * contacts.pck(), contacts.labels);
  if (subgoals.grasps > 0) {
    const double n = subgoals.grasps;
    std::printf("sub-goal error vs /truth over %d grasps: raw palm joint %.1f mm / %.2f°, %s %.1f mm / %.2f°\n",
                subgoals.grasps, 1000 * subgoals.raw_position / n, subgoals.raw_rotation / n * 57.2958,
                a.raw_palms ? "labels (raw, --raw-palms)" : "Ceres-refined", 1000 * subgoals.position / n,
                subgoals.rotation / n * 57.2958);
  }
  std::printf("wrote %s\n", a.out.c_str());
  return 0;
}

}  // namespace

Command ExtractCommand() {
  return BoundCommand<ExtractArgs>(
      "extract", "grasp intervals, contact labels (Eq. 1) and sub-goals (Eq. 2) into a g2p.labels/1 file",
      DeclareExtract, RunExtract);
}

G2P_REGISTER_COMMANDS(ExtractCommand);

}  // namespace g2p::cli
