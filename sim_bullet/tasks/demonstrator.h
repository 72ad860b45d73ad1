// The scripted demonstrator: follows a task's waypoint plan with LIBERO-style delta actions,
// with per-demo speed and smooth action noise, so demos look like modest teleoperation rather
// than one canonical path. Plans themselves vary approach choices per seed (the task's Plan).
#pragma once

#include <vector>

#include "core/random/rng.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {

// A top-down TCP orientation (fingers pointing down) whose closing direction is ±(−sin yaw, cos yaw),
// the sign chosen for the arm's comfortable range.
Eigen::Matrix3d TopDown(double yaw);

class ScriptedPolicy {
 public:
  ScriptedPolicy(const TaskInstance& env, uint64_t seed);
  robot::Action Act(const TaskInstance& env);
  bool done() const { return next_ >= plan_.size(); }

 private:
  Rng rng_;
  std::vector<Waypoint> plan_;
  size_t next_ = 0;
  int settled_ = 0;
  double speed_ = 1.0;
  std::array<double, 6> noise_{};
};

}  // namespace g2p::tasks
