// The learner registry.
#include "learners/policy/learner.h"

#include <algorithm>

#include "core/nn/checkpoint.h"
#include "core/util/check.h"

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

std::vector<Action> Learner::ActTogether(const std::vector<Policy*>& policies, const std::vector<Frame>& frames) const {
  G2P_CHECK(policies.size() == frames.size(), policies.size(), frames.size());
  std::vector<Action> actions;
  for (size_t i = 0; i < policies.size(); ++i) actions.push_back(policies[i]->Act(frames[i]));
  return actions;
}

void Learner::SetInferenceKeys(const std::vector<Setting>& settings) {
  ConfigSchema& c = config();
  for (const Setting& s : settings) {
    if (c.Has(s.key) && !c.IsInference(s.key)) {
      std::string settable;
      for (const auto& k : c.keys())
        if (k.inference) settable += (settable.empty() ? "" : ", ") + k.name;
      G2P_FAIL(s.where.empty() ? "" : s.where + ": ", name(), " key '", s.key,
               "' is fixed by training; an evaluation can set only ", settable.empty() ? "none" : settable);
    }
    c.Set(s.key, s.value, s.where);  // an unknown key: a did-you-mean
  }
  ValidateConfig();
}

namespace {
constexpr const char* kTrainedBy = "g2p.trained_by";
}

CheckpointInfo ConfigFromCheckpoint(const std::string& path, const std::string& learner, ConfigSchema& schema) {
  const CheckpointInfo info = ReadCheckpointInfo(path);
  if (info.learner != learner) G2P_FAIL(path, ": a checkpoint of '", info.learner, "', not of '", learner, "'");
  schema.SetCanonical(info.config, path);
  return info;
}

CheckpointInfo PolicyCheckpoint(const std::string& learner, const ConfigSchema& schema, const std::string& trained_by) {
  CheckpointInfo info{learner, schema.Canonical(), "", 0, {}};
  if (!trained_by.empty()) info.extra[kTrainedBy] = trained_by;
  return info;
}

std::string TrainedBy(const CheckpointInfo& info) {
  const auto it = info.extra.find(kTrainedBy);
  return it == info.extra.end() ? "" : it->second;
}

std::string PolicyRunHash(const CheckpointInfo& info) {
  const std::string run = TrainedBy(info);
  return run.empty() ? IdentityHash(info) : run;
}

std::unique_ptr<Learner> MakeLearner(const std::string& name) {
  return Learners().Get(name).make();
}

}  // namespace g2p::learners
