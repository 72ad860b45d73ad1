// The optimisation keys every policy learner has, registered, bounded and turned into an optimiser
// and a training run in one place: AdamW with a warm-up cosine schedule over `steps` steps of
// `batch` samples, a resumable checkpoint every `save_every` steps, gradient-norm clipping. Each
// learner gives its own defaults (ACT's, the original Diffusion Policy's, SmolVLA's presets).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/optim/optimizer.h"
#include "core/util/config.h"
#include "learners/policy/method.h"
#include "learners/policy/training_loop.h"

namespace g2p::learners {

struct OptimiserConfig {
  int64_t steps = 2000, batch = 32, warmup = 100, save_every = 500;
  double lr = 1e-4, weight_decay = 0.0, beta1 = 0.9, beta2 = 0.999, grad_clip = 0.0;

  // Registers steps, batch, warmup, save_every, lr, weight_decay, beta1, beta2 and grad_clip with
  // their bounds. A learner whose stored runs predate beta1/beta2 passes betas_omitted: their text
  // leaves the betas out while they hold their defaults, so those runs keep their identity.
  void Register(ConfigSchema& s, bool betas_omitted = false);
  // AdamW over these parameter groups with the betas.
  AdamW Optimiser(std::vector<ParamGroup> groups) const;
  // AdamW over a policy's parameters, grouped by its method (the readout's heads at their own
  // rate), at lr and weight_decay.
  AdamW Optimiser(const AffordanceMethod& method, const Module& model,
                  const affordance::AffordanceInjection* injection) const;
  // The loop's view: steps, batch, checkpoints, clipping, the warm-up cosine schedule.
  TrainingRun Run(const std::string& learner) const;
};

}  // namespace g2p::learners
