// The scripted demonstrator: follows a task's waypoint plan with LIBERO-style delta actions,
// with per-demo speed and smooth action noise, so demos look like modest teleoperation rather
// than one canonical path. Plans themselves vary approach choices per seed (the task's Plan).
#pragma once

#include <vector>

#include "core/random/rng.h"
#include "sim_bullet/tasks/policy.h"

namespace g2p::tasks {

// A top-down TCP orientation (fingers pointing down) whose closing direction is ±(−sin yaw, cos yaw),
// the sign chosen for the arm's comfortable range.
Eigen::Matrix3d TopDown(double yaw);

// Privileged: it reads the world it was made for (the TCP pose, through the plan), which is what
// makes it a demonstrator and not a policy that could be learned from observations.
class ScriptedDemonstrator final : public Policy {
 public:
  ScriptedDemonstrator(const TaskInstance& env, uint64_t seed);
  robot::Action Act(const Observation&) override;
  bool done() const { return next_ >= plan_.size(); }

 private:
  const TaskInstance& env_;
  Rng rng_;
  std::vector<Waypoint> plan_;
  size_t next_ = 0;
  int settled_ = 0;
  double speed_ = 1.0;
  std::array<double, 6> noise_{};
};

}  // namespace g2p::tasks
