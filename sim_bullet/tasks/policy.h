// What acts in a task: the scripted demonstrator, a zero policy, a replay of recorded actions,
// and (through experiments/policy/) trained policies. One instance per rollout: policies keep
// state. A policy acts on the observation alone; the scripted demonstrator, the one privileged
// actor, is given its rollout's world when it is made.
#pragma once

#include <memory>
#include <vector>

#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {

class Policy {
 public:
  virtual ~Policy() = default;
  virtual robot::Action Act(const Observation& obs) = 0;
  virtual bool needs_images() const { return false; }
  virtual bool needs_privileged_state() const { return false; }  // diagnostics only (Observation)
};


class ZeroPolicy : public Policy {  // all zeros: the arm holds still with the gripper half-commanded
 public:
  robot::Action Act(const Observation&) override { return {}; }
};

class ReplayPolicy : public Policy {  // the recorded actions, then zeros
 public:
  explicit ReplayPolicy(std::vector<robot::Action> actions) : actions_(std::move(actions)) {}
  robot::Action Act(const Observation&) override {
    return next_ < actions_.size() ? actions_[next_++] : robot::Action{};
  }

 private:
  std::vector<robot::Action> actions_;
  size_t next_ = 0;
};

}  // namespace g2p::tasks
