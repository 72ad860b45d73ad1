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
// makes it a demonstrator and not a policy that could be learned from observations. The
// consistent operator (operator.h) also has a teleoperator's imperfections: hesitations (the hand
// still for 3–11 steps, about once every 70 steps) and overshoots past a waypoint of a free move,
// then corrected; the diverse one, the former demonstrator, has neither.
class ScriptedDemonstrator final : public Policy {
 public:
  static constexpr double kHesitationPerStep = 0.015;
  // Part of every demos file's and scripted evaluation's identity (TaskSpec::SettingKey): raised
  // whenever what the demonstrator does for a given seed changes, so stores never mix the two.
  static constexpr int kVersion = 2;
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
  bool imperfect_ = false;
  int pause_ = 0;  // steps left of a hesitation
  std::array<double, 6> noise_{};
};

}  // namespace g2p::tasks
