// The optimisation loop every policy learner runs, so resuming, logging, checkpoints and the
// refusal of a diverging run behave the same for all of them: steps from the resumed checkpoint
// (or 0) to the end; per step the learner's loss, backward, gradient clipping, a stop naming the
// step when the loss or the gradient is non-finite, the schedule's learning rate, the optimiser
// step, the learner's after-step hook (an EMA), one JSONL line, a resumable checkpoint every
// save_every steps and at the end.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/autodiff/var.h"
#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "learners/policy/learner.h"

namespace g2p::learners {

struct LossValue {
  Var total;
  std::vector<std::pair<std::string, Var>> terms;  // logged by name
};

struct TrainingRun {
  std::string learner;  // names the run in errors
  int64_t steps = 0, batch = 0, save_every = 0;
  double grad_clip = 0;  // ≤ 0: no clipping (the norm is still logged)
  Schedule schedule;
};

// A training run's identity for the resume check: the learner, its training keys (not the
// inference-time ones), the seed and the demos' content hash (a learner with methods then names
// its pre-trained heads: AffordanceMethod::NameHeadsByContent).
CheckpointInfo RunIdentity(const std::string& learner, const ConfigSchema& schema, uint64_t seed, const TrainSet& data);

// `state` is what last.safetensors in options.out_dir holds besides the optimiser; `run_info`
// names the run (learner, canonical config with seed and data hash) for the resume check.
void RunTraining(const TrainingRun& run, const TrainOptions& options, Module& state, Optimizer& optimizer,
                 const std::vector<Var>& params, CheckpointInfo run_info,
                 const std::function<LossValue(int64_t step)>& loss_at,
                 const std::function<void(int64_t step)>& after_step = nullptr);

}  // namespace g2p::learners
