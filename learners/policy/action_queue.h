// The chunk queue every chunking policy here acts from: the actions of the last prediction still
// to execute, sent as commands (a predicted pose target becomes the Δ from where the hand is, when
// the learner predicts targets), and the affordance readout of that prediction for drawing.
#pragma once

#include <deque>
#include <optional>
#include <vector>

#include "learners/policy/learner.h"
#include "learners/policy/pose_targets.h"

namespace g2p::learners {

class ActionQueue {
 public:
  explicit ActionQueue(std::optional<PoseTargets> targets) : targets_(std::move(targets)) {}
  bool empty() const { return queue_.empty(); }
  // Actions [first, last) of a prediction are what the next steps execute.
  void Start(std::vector<Action>::const_iterator first, std::vector<Action>::const_iterator last, Readout readout) {
    queue_.assign(first, last);
    readout_ = std::move(readout);
  }
  // The next action, as the command to send at this frame.
  Action Next(const Frame& frame) {
    const Action a = queue_.front();
    queue_.pop_front();
    return Command(a, frame);
  }
  Action Command(const Action& a, const Frame& frame) const {
    return targets_ ? targets_->ToCommand(a, frame.ee_pos, frame.ee_ori) : a;
  }
  const Readout& readout() const { return readout_; }
  void set_readout(Readout r) { readout_ = std::move(r); }

 private:
  const std::optional<PoseTargets> targets_;  // read once from the checkpoint's buffer
  std::deque<Action> queue_;
  Readout readout_;
};

}  // namespace g2p::learners
