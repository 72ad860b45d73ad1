// Pre-training the affordance heads on a gameplay feature cache (Sec. III-C): AdamW with a
// warm-up + cosine schedule and gradient clipping, an episode-level train/validation split,
// validation PCK@8 every few hundred steps, a JSONL metrics log, the best checkpoint kept, and
// exact resumption from the last checkpoint (weights, optimiser moments, step; batches are drawn
// from (seed, step) so a resumed run sees the batches an uninterrupted one would). Resuming is an
// identity check: the last checkpoint must hold this run (same options, same data by content),
// or it is refused with the keys that differ. A non-finite loss term or gradient stops training
// with an error naming the step and the term.
#pragma once

#include <functional>
#include <string>

#include "core/util/config.h"
#include "learners/affordance/evaluate.h"
#include "learners/affordance/feature_cache.h"

namespace g2p::affordance {

struct PretrainOptions {
  std::string out;  // best checkpoint (.safetensors); OUT.last.safetensors for resuming; OUT.jsonl log
  int64_t steps = 2000;
  int64_t batch = 64;
  double lr = 1e-3, weight_decay = 1e-4;
  int64_t warmup = 100;
  double sigma_cells = 1.5;   // of the Gaussian heatmap target, in 64-grid cells
  double val_fraction = 0.2;  // of episodes
  int64_t eval_every = 200;
  uint64_t seed = 0;
  // from_mean: the sub-goal head starts as the training rows' mean sub-goal (its last layer's
  // weights 0, its bias the mean) and is kept at its own best validation step, so it is never
  // kept worse on held-out episodes than the mean it started from; joint: random initialisation,
  // kept at the contact head's best step (the paper's recipe, and this program's before).
  std::string subgoal_fit = "from_mean";
};

// Every option but `out`, by name (the keys a config file or --set may set); the run's identity.
ConfigSchema PretrainSchema(PretrainOptions& o);
// What a checkpoint of this run records as its config: the options and the data's content hash.
std::string PretrainConfig(const CachedSet& data, const PretrainOptions& o);

struct PretrainProgress {
  int64_t step = 0, steps = 0;
  double loss = 0, heatmap = 0, coord = 0, position = 0, rotation = 0;
  double val_pck8 = -1;  // −1 until the first validation
  double seconds = 0;
};

struct PretrainResult {
  AffordanceMetrics best;  // validation metrics of the kept checkpoint
  int64_t best_step = 0, train_rows = 0, val_rows = 0;
  double samples_per_s = 0;
  bool resumed = false;
};

// The split used by pre-training: rows of validation episodes, rows of the rest.
void SplitByEpisode(const CachedSet& data, double val_fraction, std::vector<int64_t>* train, std::vector<int64_t>* val);

// Loads pre-trained heads from a checkpoint: one written by g2p pretrain, or by another program
// (PyTorch's, without g2p metadata); a checkpoint another learner wrote is refused by name.
void LoadHeads(AffordanceHeads& heads, const std::string& path);

PretrainResult Pretrain(const CachedSet& data, const PretrainOptions& o,
                        const std::function<void(const PretrainProgress&)>& progress = {});

}  // namespace g2p::affordance
