// The comparison every learner with an affordance branch runs (the paper's methods): target_only
// (no branch), scratch (randomly initialised heads, trained jointly), ours (heads from a
// pre-training checkpoint, jointly fine-tuned at a fraction of the policy's rate, or frozen);
// and the readout's switches (K, contact, sub-goal: the ablations). One struct, so the keys,
// their help and their checks are the same in every learner.
#pragma once

#include <string>
#include <vector>

#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "core/util/config.h"
#include "learners/affordance/injection.h"

namespace g2p::learners {

struct AffordanceMethod {
  std::string name = "target_only";  // key "method"
  std::string checkpoint;            // "affordance.checkpoint"
  double lr_scale = 0.1;             // "affordance.lr_scale"
  bool freeze = false;               // "affordance.freeze"
  affordance::InjectionConfig injection;

  void Register(ConfigSchema& s);
  // Throws naming the learner: an unknown method, ours without heads, a branch injecting nothing.
  void Validate(const std::string& learner) const;
  bool has_branch() const { return name != "target_only"; }
  // For ours, the pre-trained heads into the injection's (a no-op otherwise).
  void LoadPretrained(affordance::AffordanceInjection* injection) const;
  // For ours, names the heads in a training's identity by their content, not their path (a
  // results store moved elsewhere still resumes its trainings): appends
  // affordance_heads_content_hash= to run->config, which keeps the path for the record, and sets
  // run->config_hash over the config without the path line. A no-op for the other methods.
  void NameHeadsByContent(CheckpointInfo* run) const;
  // The AdamW groups of joint fine-tuning: the model's parameters at lr, the heads' (when the
  // model has them) at lr · lr_scale, none when frozen.
  std::vector<ParamGroup> Groups(const Module& model, const affordance::AffordanceInjection* injection, double lr,
                                 double weight_decay) const;
};

}  // namespace g2p::learners
