// The learner registry.
#include "learners/policy/learner.h"

namespace g2p::learners {

Registry<LearnerEntry>& Learners() {
  static Registry<LearnerEntry> registry("learner");
  return registry;
}

std::unique_ptr<Learner> MakeLearner(const std::string& name) {
  return Learners().Get(name).make();
}

}  // namespace g2p::learners
