#include "learners/policy/optimiser_config.h"

namespace g2p::learners {

void OptimiserConfig::Register(ConfigSchema& s, bool betas_omitted) {
  s.Add("steps", &steps, "optimiser steps");
  s.Add("batch", &batch, "samples per step");
  s.Add("warmup", &warmup, "linear warm-up steps before the cosine decay");
  s.Add("save_every", &save_every, "steps between resumable checkpoints");
  s.Add("lr", &lr, "peak learning rate of the policy (AdamW)");
  s.Add("weight_decay", &weight_decay, "AdamW's decoupled weight decay");
  s.Add("beta1", &beta1, "AdamW's β1");
  s.Add("beta2", &beta2, "AdamW's β2");
  s.Add("grad_clip", &grad_clip, "gradient-norm clipping (0: none)");
  if (betas_omitted) s.MarkOmittedAtDefault({"beta1", "beta2"});
  s.MarkAtLeast({"lr", "weight_decay", "grad_clip", "warmup", "beta1", "beta2"}, 0);
  s.MarkAtLeast({"steps", "batch", "save_every"}, 1);
}

AdamW OptimiserConfig::Optimiser(std::vector<ParamGroup> groups) const {
  return AdamW(std::move(groups), {.beta1 = beta1, .beta2 = beta2});
}

AdamW OptimiserConfig::Optimiser(const AffordanceMethod& method, const Module& model,
                                 const affordance::AffordanceInjection* injection) const {
  return Optimiser(method.Groups(model, injection, lr, weight_decay));
}

TrainingRun OptimiserConfig::Run(const std::string& learner) const {
  return {learner, steps, batch, save_every, grad_clip, {Schedule::Kind::kWarmupCosine, warmup, steps}};
}

}  // namespace g2p::learners
