// The glue every policy learner here shares (ACT, Diffusion Policy, the SmolVLA-like VLA), written
// once: its keys' schema; the observation encoder; the proprio and action normalisers, the pose
// reference (with pose targets) and a state normaliser (the privileged diagnostics) wired with its
// model into the one name tree a policy checkpoint holds; the identity of the run that trained it;
// and Save / Load of that checkpoint, which leave the model in evaluation mode. A learner supplies
// its keys, its model (Build), its training and how it acts (as robomimic's Algo and LeRobot's
// PreTrainedPolicy own the rest for theirs).
#pragma once

#include <memory>
#include <string>

#include "core/nn/module.h"
#include "learners/policy/learner.h"
#include "learners/policy/observation.h"
#include "learners/policy/pose_targets.h"

namespace g2p::learners {

class PolicyLearner : public Learner {
 public:
  ConfigSchema& config() final { return schema_; }
  void Save(const std::string& path) const final;
  void Load(const std::string& path) final;

 protected:
  // name: the registered name (the schema's and the checkpoint's); display: for messages ("ACT").
  PolicyLearner(const std::string& name, std::string display);
  // A fresh, untrained encoder and model from the keys (seeded), wired by WireCheckpoint.
  virtual void Build(uint64_t seed) = 0;
  // Puts `model` and new normalisers into state_ under the checkpoint's names: model,
  // proprio_normalizer, action_normalizer, state_normalizer (when state_dim > 0), pose_reference
  // (with pose_targets).
  void WireCheckpoint(Module* model, bool pose_targets, int64_t state_dim);
  // Throws "<display>: <what>" unless a model was trained or loaded.
  void CheckBuilt(const char* what) const;

  ConfigSchema schema_;
  std::string trained_by_;  // the training run that made the weights (learners::PolicyCheckpoint)
  std::unique_ptr<ObservationEncoder> encoder_;
  std::unique_ptr<Normalizer> proprio_norm_, action_norm_, state_norm_;
  std::unique_ptr<PoseReference> pose_reference_;  // with pose_targets
  std::unique_ptr<Container> state_;               // what a policy checkpoint holds

 private:
  std::string display_;
  Module* model_ = nullptr;
};

}  // namespace g2p::learners
