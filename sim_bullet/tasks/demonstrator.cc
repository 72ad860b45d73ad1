// Waypoints to delta actions.
#include "sim_bullet/tasks/demonstrator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace g2p::tasks {

Eigen::Matrix3d TopDown(double yaw) {
  // A parallel gripper is symmetric under a half turn: take the yaw within ±90° of the home
  // pose's (π), so the last joint never winds into its limit.
  yaw -= 2 * std::numbers::pi * std::floor((yaw - std::numbers::pi / 2) / (2 * std::numbers::pi));
  if (yaw > 1.5 * std::numbers::pi) yaw -= std::numbers::pi;
  Eigen::Matrix3d r;
  const Eigen::Vector3d y(-std::sin(yaw), std::cos(yaw), 0), z(0, 0, -1);
  r << y.cross(z), y, z;
  return r;
}

// A teleoperator overshoots now and then on the free moves between waypoints and corrects: before
// such a waypoint (one reached loosely, at travel height: not a grasp or a placement), a detour
// 2–5 cm beyond it, horizontally, along the way the hand was going.
std::vector<Waypoint> WithOvershoots(const std::vector<Waypoint>& plan, Rng& rng) {
  std::vector<Waypoint> out;
  for (size_t i = 0; i < plan.size(); ++i) {
    const Waypoint& w = plan[i];
    if (i > 0 && w.tolerance >= 0.02 && w.gripper == plan[i - 1].gripper && rng.Bernoulli(0.35)) {
      Eigen::Vector3d along = w.tcp.translation() - plan[i - 1].tcp.translation();
      along.z() = 0;
      if (along.norm() > 0.03) {
        Waypoint past = w;
        past.tcp.translation() +=
            along.normalized() * rng.Uniform(0.02, 0.05) + Eigen::Vector3d(rng.Normal(0, 0.01), rng.Normal(0, 0.01), 0);
        past.settle_steps = 0;
        out.push_back(past);
      }
    }
    out.push_back(w);
  }
  return out;
}

ScriptedDemonstrator::ScriptedDemonstrator(const TaskInstance& env, uint64_t seed) : env_(env), rng_(seed, 0xd3e0) {
  Operator op(env.spec().operator_style(), rng_);
  plan_ = env.spec().Plan(env, op);
  speed_ = rng_.Uniform(0.55, 0.95);  // a steadier or a hastier operator
  imperfect_ = op.style() == OperatorStyle::kConsistent;
  if (imperfect_) plan_ = WithOvershoots(plan_, rng_);
}

robot::Action ScriptedDemonstrator::Act(const Observation&) {
  robot::Action a{};
  if (done()) {
    a[6] = -1;
    return a;
  }
  const Waypoint& w = plan_[next_];
  // A hesitation: the hand holds still for a few steps, gripper as it was.
  if (imperfect_ && pause_ == 0 && rng_.Bernoulli(kHesitationPerStep)) pause_ = static_cast<int>(rng_.Integer(3, 12));
  if (pause_ > 0) {
    --pause_;
    a[6] = w.gripper;
    return a;
  }
  const Eigen::Isometry3d tcp = env_.arm().Tcp();
  const Eigen::Vector3d dp = w.tcp.translation() - tcp.translation();
  const Eigen::AngleAxisd err(w.tcp.linear() * tcp.linear().transpose());
  const Eigen::Vector3d dr = err.angle() * err.axis();
  // Smooth noise (an Ornstein–Uhlenbeck process), fading near the target so placements land.
  const double fade = std::clamp(dp.norm() / 0.05, 0.0, 1.0);
  for (double& n : noise_) n = 0.88 * n + 0.05 * rng_.Normal();
  Eigen::Vector3d move = dp / robot::kMaxStepM, turn = dr / robot::kMaxStepRad;
  if (move.norm() > speed_) move *= speed_ / move.norm();
  if (turn.norm() > speed_) turn *= speed_ / turn.norm();
  for (int k = 0; k < 3; ++k) {
    a[k] = std::clamp(move[k] + fade * noise_[k], -1.0, 1.0);
    a[3 + k] = std::clamp(turn[k] + 0.3 * fade * noise_[3 + k], -1.0, 1.0);
  }
  a[6] = w.gripper;
  if (dp.norm() < w.tolerance && err.angle() < 0.1 && ++settled_ > w.settle_steps) {
    ++next_;
    settled_ = 0;
  }
  return a;
}

}  // namespace g2p::tasks
