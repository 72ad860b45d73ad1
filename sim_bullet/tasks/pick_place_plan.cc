// Pick-and-place waypoints.
#include "sim_bullet/tasks/pick_place_plan.h"

#include <algorithm>

#include "sim_bullet/tasks/demonstrator.h"

namespace g2p::tasks {

std::vector<Waypoint> PickPlacePlan(const TaskInstance& env, const PickPlace& p, Rng& rng) {
  const Eigen::Vector3d origin = env.world().Pose(p.object).translation().cast<double>();
  const Eigen::Vector3d grasp = origin + p.grasp_offset;
  const Eigen::Vector3d drop = p.place + p.grasp_offset;
  const Eigen::Matrix3d r = TopDown(p.yaw);
  auto at = [&](const Eigen::Vector3d& x, double gripper, double tolerance = 0.012, int settle = 0) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = r;
    t.translation() = x;
    return Waypoint{t, gripper, tolerance, settle};
  };
  const double above = rng.Uniform(0.1, 0.16), lift = rng.Uniform(0.12, 0.2);
  const double carry = std::max(grasp.z() + lift, drop.z() + p.clearance);
  // A detour sideways on the way, different every demo, as an operator's path wanders.
  const Eigen::Vector3d mid = 0.5 * (grasp + drop) + Eigen::Vector3d(rng.Uniform(-0.06, 0.06), rng.Uniform(-0.06, 0.06), 0);
  // First up, then over: moving straight from the start would sweep the fingers through what
  // stands between.
  const Eigen::Vector3d start = env.arm().Tcp().translation();
  const double over = std::max(start.z(), grasp.z() + above);
  return {at(Eigen::Vector3d(start.x(), start.y(), over), -1, 0.03),
          at(grasp + Eigen::Vector3d(0, 0, above), -1, 0.02),
          at(grasp, -1, 0.006),
          at(grasp, 1, 0.01, 8),  // close
          at(Eigen::Vector3d(grasp.x(), grasp.y(), carry), 1, 0.03),
          at(Eigen::Vector3d(mid.x(), mid.y(), carry), 1, 0.04),
          at(Eigen::Vector3d(drop.x(), drop.y(), carry), 1, 0.015),
          at(drop, 1, 0.008),
          at(drop, -1, 0.02, 6),  // open
          at(drop + Eigen::Vector3d(0, 0, 0.1), -1, 0.03)};
}

}  // namespace g2p::tasks
