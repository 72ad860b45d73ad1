// An experiment declared in an INI file: its grid (tasks × learners × variants × demos × seeds),
// rollouts, the gameplay side's settings and any learner key, with ablations as overlay files.
//
//   [experiment]                      [pretrain]            [act]          [learner]
//   tasks = bottle_on_cabinet, …      players = 4           steps = 300    affordance.k = 3
//   methods = target_only, scratch, ours                    (ACT's keys)   (every learner's)
//   ablations = k1, no_contact        (ablations/k1.ini laid over method ours: one more variant)
//
// Parsed with Boost.Program_options (every key registered with its type, default and help); an
// unknown key, a bad value or a missing file is an error naming the file, the line and the key.
// Later settings win: the experiment file, then each --overlay file, then each --set.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/data/gameplay/grasp_intervals.h"
#include "core/util/config.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::registry {

// A value as given and where it was given.
struct SourcedValue {
  std::string value, where;  // where: "file:line" or "--set"
};
// Learner keys by name ("method", "affordance.k"), each with where it was set.
using LearnerKeys = std::map<std::string, SourcedValue>;

// A column of the grid: a method, or an ablation (an overlay on method ours).
struct Variant {
  std::string name;      // "target_only", "scratch", "ours", or the ablation's ("k1")
  std::string ablation;  // "" for a plain method
  LearnerKeys keys;      // the overlay's learner keys (method ours, then the file's)
};

struct PlayFeatureSettings {
  int players = 4;
  double minutes = 3;
  int stride = 3, dr = 1;
  double dr_hide_hands = 0;           // fraction of DR variants drawn without the hands (embodiment augmentation)
  std::string backbone = "embedded";  // of the game features, and so of every learner's observations
  uint64_t seed = 0;
};

// A closed-form objective in place of the grid: one `probe` stage whose result is its value.
struct ProbeSettings {
  std::string function;  // "quadratic", or "" for none
  double x = 0, y = 1;
};

struct Experiment {
  std::string name, file;
  std::vector<std::string> tasks, learners;
  std::vector<Variant> variants;
  std::vector<int> demos;
  std::vector<uint64_t> seeds;
  int rollouts = 50;
  int rollout_batch = 1;  // > 1: a learned policy's rollouts in lockstep, this many worlds at a time
  uint64_t eval_seed = 1000;
  std::string table;       // the paper's table the report lays this out as ("2", "3", "4", "5"; "" none)
  bool analyze = false;    // the data-level analysis (Table V) of the play recordings and the tasks' demos
  bool labels = false;     // the play's labels alone (the extract stage), scored against the truth
  bool prior = false;      // the pre-trained prior's evaluation (pipeline/prior_stage.h)
  bool multitask = false;  // one model on every task's demos (the instruction decides), evaluated per task
  PlayFeatureSettings play;
  std::string pretrain_canonical;  // the pre-training's keys (PretrainSchema), canonical text
  int demos_num = 0;               // demos per file (0: the largest of `demos`)
  uint64_t demos_seed = 0;
  tasks::TaskSetting setting;     // experiment.variation, demos.operator
  GraspConfig grasp;              // [extract]: the grasp detector's thresholds
  std::string extract_canonical;  // the [extract] keys differing from the defaults, canonical text
  ProbeSettings probe;
  // [learner] keys for every learner, [NAME] keys for learner NAME (applied after [learner]).
  std::map<std::string, LearnerKeys> learner_keys;  // by learner name; "learner" for all
  std::string resolved_ini;                         // every key with its final value, as an INI file
  // The keys differing from their defaults and the learner keys set, "section.key = value", sorted:
  // the experiment as declared, unchanged by keys a newer g2p adds at their defaults.
  std::vector<std::string> declared;

  // The learner keys of one cell, in the order they apply.
  LearnerKeys CellKeys(const std::string& learner, const Variant& v) const;
};

// Throws g2p::Error naming the file, line and key for anything malformed.
Experiment LoadExperiment(const std::string& file, const std::vector<std::string>& overlays = {},
                          const std::vector<std::string>& sets = {});

// The folder ablation names resolve in: `ablations/` beside the experiment file or in one of its
// parent folders (the repository's), else the build's source tree.
std::string AblationsDir(const std::string& experiment_file);

// Every key an experiment file may hold, with type, default and help (for `g2p run --keys`).
std::vector<ConfigSchema::Key> ExperimentKeyTable();

}  // namespace g2p::registry
