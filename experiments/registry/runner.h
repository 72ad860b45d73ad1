// Runs a plan's stages in parallel, resumably. Each stage writes into STAGE_DIR.partial and is
// renamed to STAGE_DIR once its result.json is written (under STAGE_DIR.lock, so a local run and
// cluster tasks sharing the store never run one stage twice at once), so a `kill -9` at any moment loses no
// finished stage and leaves no half-written one where a finished one belongs; a rerun skips what
// is done (training resumes from its last checkpoint). A failed stage records its error in
// STAGE_DIR.failed.json, the stages depending on it are skipped, the rest go on. Every completion
// is appended to STORE/journal.jsonl.
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "experiments/registry/plan.h"

namespace g2p::registry {

enum class StageState { kDone, kPending, kFailed, kSkipped };

struct RunOptions {
  int jobs = 1;     // stages at once; the cores are divided among them
  int threads = 0;  // all cores when 0
  bool dry_run = false;
};

struct RunReport {
  std::vector<StageState> states;   // per stage, after the run
  std::vector<std::string> errors;  // per stage: the failure's message, or ""
  int already_done = 0, ran = 0, failed = 0, skipped = 0;
  double seconds = 0;
};

// Seconds per unit of work by stage kind, measured by earlier runs on this machine
// (STORE/timings.json), with defaults for kinds never measured.
class Timings {
 public:
  explicit Timings(std::string store);
  double Estimate(const Stage& s) const;
  // Adds a measurement and saves, merging with what other processes saved meanwhile.
  void Record(const Stage& s, double seconds);

 private:
  void Load();
  std::string path_;
  std::map<std::string, std::pair<double, double>> per_kind_;  // kind → (units, seconds)
};

// The state of every stage in the store, before running anything.
std::vector<StageState> Survey(const Plan& plan, const std::string& store);

// The store's account of a plan without running anything: done stages, failed ones with the error
// their STAGE_DIR.failed.json holds, the stages behind a failure as skipped, the rest pending.
// What a cluster run's report is written from.
RunReport SurveyReport(const Plan& plan, const std::string& store);

// The index of the stage `selector` names ("KIND/HASH" or "HASH"); throws naming the experiment
// when the plan has no such stage (its file or overlays changed since the stage was submitted).
int FindStage(const Plan& plan, const std::string& selector, const std::string& experiment);

// Runs one stage of the plan as a cluster task does: its inputs must be done; a stage already done
// is left alone. SIGTERM or SIGINT (Slurm's warning before the time limit, scancel) leaves it
// incomplete: a resumable stage keeps its partial output (training resumes from its checkpoint),
// any other has its temporary directory removed; the process then exits 128 + the signal.
// Returns the stage's final state (kDone or kFailed; the failure is in STAGE_DIR.failed.json).
StageState RunSingleStage(const Plan& plan, const std::string& store, int stage, int threads, std::ostream& progress);

// Prints the stage graph: per kind, what is done, what will run and the estimated wall time.
void PrintDryRun(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& out);

RunReport RunPlan(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& progress);

}  // namespace g2p::registry
