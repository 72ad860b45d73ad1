// The policy learners' shared glue (see policy_learner.h).
#include "learners/policy/policy_learner.h"

#include "core/data/io/demos.h"
#include "core/nn/checkpoint.h"
#include "core/util/check.h"
#include "learners/policy/frame.h"

namespace g2p::learners {

PolicyLearner::PolicyLearner(const std::string& name, std::string display)
    : schema_(name), display_(std::move(display)) {}

void PolicyLearner::WireCheckpoint(Module* model, bool pose_targets, int64_t state_dim) {
  model_ = model;
  proprio_norm_ = std::make_unique<Normalizer>(kProprioDim);
  action_norm_ = std::make_unique<Normalizer>(kActionDim);
  state_ = std::make_unique<Container>();
  state_->Adopt("model", model);
  state_->Adopt("proprio_normalizer", proprio_norm_.get());
  state_->Adopt("action_normalizer", action_norm_.get());
  state_norm_.reset();
  if (state_dim > 0) {
    state_norm_ = std::make_unique<Normalizer>(state_dim);
    state_->Adopt("state_normalizer", state_norm_.get());
  }
  pose_reference_.reset();
  if (pose_targets) {
    pose_reference_ = std::make_unique<PoseReference>();
    state_->Adopt("pose_reference", pose_reference_.get());
  }
}

void PolicyLearner::CheckBuilt(const char* what) const {
  if (!state_) G2P_FAIL(display_, ": ", what);
}

void PolicyLearner::Save(const std::string& path) const {
  CheckBuilt("nothing trained to save");
  SaveCheckpoint(path, *state_, nullptr, PolicyCheckpoint(name(), schema_, trained_by_));
}

void PolicyLearner::Load(const std::string& path) {
  trained_by_ = TrainedBy(ConfigFromCheckpoint(path, name(), schema_));
  Build(0);
  LoadCheckpoint(path, *state_, nullptr, name());
  model_->Train(false);
}

}  // namespace g2p::learners
