// `g2p bench data`: the data pipeline at growing amounts of play, to show its cost grows linearly in
// the hours of play and its memory not at all. For each amount, in a fresh folder, the gameplay
// stages of the registry's plan (experiments/registry/plan.h) for that much play:
//   play      equal sessions of at most `player_minutes` each
//   extract   the grasp labels of those recordings
//   features  the feature cache of the labels (DR 1, stride 2, the chosen backbone)
//   pretrain  the heads for a fixed number of steps (its cost is the steps' plus one pass over
//             the cache at load, so only the load part may grow with the data)
// Each stage is `g2p run --stage KIND/HASH` as a child process, so its wall time, CPU time and
// peak RSS (wait4's rusage) are the stage's own and a stage's leaks cannot hide in another's
// figure. The scaling figures use CPU time, which other work on the machine does not inflate (much).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace g2p::bench {

struct DataOptions {
  std::vector<double> hours = {1, 2, 10};
  double player_minutes = 30;  // the paper-scale shape: 20 players × 30 min = 10 hours
  int64_t pretrain_steps = 200;
  std::string backbone = "embedded";
  std::string dir;  // where the runs go (each amount in a folder of its own); must not exist yet
  bool keep = false;  // keep the data (else each amount's folder is removed after it is measured)
  int threads = 0;    // passed to every stage (0: all cores)
  uint64_t seed = 0;
};

struct StageCost {
  std::string stage;
  double seconds = 0;      // wall
  double cpu_seconds = 0;  // user + system: what the stage costs on a machine that also runs other work
  int64_t peak_rss_bytes = 0;
  int64_t output_bytes = 0;  // what the stage wrote (recordings, labels, cache, checkpoint)
};

struct DataRun {
  double hours = 0;
  int players = 0;
  double minutes = 0;  // per player
  std::vector<StageCost> stages;
};

// The players and minutes each that make `hours` of play in sessions of at most player_minutes.
void PlayShape(double hours, double player_minutes, int* players, double* minutes);

std::vector<DataRun> RunDataWorkloads(const DataOptions& o);
std::string ToJson(const std::vector<DataRun>& runs);
// Per stage and amount: wall and CPU seconds, CPU seconds per hour of play, peak RSS; and the
// scaling figures — CPU time per doubling of play beyond linear (between consecutive amounts h1 < h2 with times t1, t2:
// ((t2/t1) / (h2/h1)) ^ (1 / log2(h2/h1)), 1 = linear) and the peak RSS of the largest amount over
// the smallest's.
std::string ToTable(const std::vector<DataRun>& runs);

}  // namespace g2p::bench
