// The learner registry.
#include "learners/policy/learner.h"

#include <algorithm>

namespace g2p::learners {

Registry<LearnerEntry>& Learners() {
  static Registry<LearnerEntry> registry("learner");
  return registry;
}

Readout ReadoutOf(const Tensor& peaks, const Tensor& subgoal) {
  Readout r;
  if (peaks.defined())
    for (int64_t k = 0; k < peaks.size(1); ++k)
      r.peaks.push_back({peaks.data()[k * 3], peaks.data()[k * 3 + 1], peaks.data()[k * 3 + 2]});
  if (subgoal.defined()) std::copy_n(subgoal.data(), 9, r.subgoal.begin());
  return r;
}

std::unique_ptr<Learner> MakeLearner(const std::string& name) {
  return Learners().Get(name).make();
}

}  // namespace g2p::learners
