// The seam between the task replicas and the learners: a rollout's observation becomes the
// learners' Frame exactly as a demos file's step does (learners/policy/frame.h), and a
// learner's per-rollout Policy acts in the rollout harness as a tasks::Policy.
#pragma once

#include <memory>
#include <string>

#include "learners/policy/learner.h"
#include "sim_bullet/tasks/policy.h"

namespace g2p::experiments {

learners::Frame ToFrame(const tasks::Observation& obs, const std::string& instruction);

// A learned policy in a task rollout: it sees Frames (images, proprio, the instruction), never
// the TaskInstance.
class LearnedTaskPolicy final : public tasks::Policy {
 public:
  LearnedTaskPolicy(std::unique_ptr<learners::Policy> policy, std::string instruction, bool privileged = false)
      : policy_(std::move(policy)), instruction_(std::move(instruction)), privileged_(privileged) {}
  robot::Action Act(const tasks::Observation& obs) override { return policy_->Act(ToFrame(obs, instruction_)); }
  bool needs_images() const override { return true; }
  bool needs_privileged_state() const override { return privileged_; }
  const learners::Policy& policy() const { return *policy_; }

 private:
  std::unique_ptr<learners::Policy> policy_;
  std::string instruction_;
  bool privileged_;
};

}  // namespace g2p::experiments
