// The pipeline's stages as functions, shared by the single-purpose commands (`g2p play`,
// `extract`, `demos`) and by the registry's stages (experiments/registry/plan.cc), which chain them.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/gameplay/grasp_intervals.h"
#include "core/data/gameplay/label_quality.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::pipeline {

struct PlayOptions {
  int players = 1;
  double minutes = 1;
  uint64_t seed = 0;
  std::string out, layout, recipe;
};
// Sessions in parallel, one file each (kitchen_s<seed>_p<player>.h5); returns the paths.
// progress(done, players, frames so far).
std::vector<std::string> Play(const PlayOptions& o, const std::function<void(int, int, int64_t)>& progress = {});

struct ExtractResult {
  Labels labels;
  GraspRuleCounts counts;
  IntervalScores intervals;  // against /truth, where the recordings have it
  ContactScores contacts;
  SubgoalErrors subgoals;  // summed; divide by subgoals.grasps
};
ExtractResult Extract(const std::vector<std::string>& files, const GraspConfig& config, bool refine,
                      const std::function<void(int, int)>& progress = {});

// Steps a scripted demo records past the task's first success (the release and the retreat, half
// a second at 20 Hz); the demo counts only if the task still holds at its end.
inline constexpr int kDemoStepsAfterSuccess = 10;

// Scripted demonstrations of a task: seeds seed, seed+1, … until n succeed (successes in seed
// order, so the file depends on the arguments only); throws if too few succeed.
struct DemosResult {
  int demos = 0, attempts = 0;
  int64_t steps = 0;
};
DemosResult ScriptedDemos(const tasks::TaskSpec& task, int n, uint64_t seed, const std::string& out,
                          const std::function<void(int, int)>& progress = {}, const DemosOptions& layout = {});
std::string EnvArgs(const tasks::TaskSpec& t, uint64_t seed);  // data.attrs["env_args"]

}  // namespace g2p::pipeline
