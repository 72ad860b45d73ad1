// Runs a plan's stages in parallel, resumably. Each stage writes into STAGE_DIR.partial and is
// renamed to STAGE_DIR once its result.json is written, so a `kill -9` at any moment loses no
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
  void Record(const Stage& s, double seconds);  // and saves
 private:
  std::string path_;
  std::map<std::string, std::pair<double, double>> per_kind_;  // kind → (units, seconds)
};

// The state of every stage in the store, before running anything.
std::vector<StageState> Survey(const Plan& plan, const std::string& store);

// Prints the stage graph: per kind, what is done, what will run and the estimated wall time.
void PrintDryRun(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& out);

RunReport RunPlan(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& progress);

}  // namespace g2p::registry
