// Pick-and-place waypoints.
#include "sim_bullet/tasks/pick_place_plan.h"

#include <algorithm>

#include "sim_bullet/tasks/demonstrator.h"

namespace g2p::tasks {

Waypoint WaypointAt(const Eigen::Vector3d& p, const Eigen::Matrix3d& r, double gripper, double tolerance, int settle) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = p;
  return {t, gripper, tolerance, settle};
}

std::vector<Waypoint> ApproachAndGrasp(const TaskInstance& env, const Eigen::Vector3d& grasp, const Eigen::Matrix3d& r,
                                       double above, double carry) {
  // First up, then over: moving straight from the start would sweep the fingers through what
  // stands between.
  const Eigen::Vector3d start = env.arm().Tcp().translation();
  const double over = std::max(start.z(), grasp.z() + above);
  return {WaypointAt(Eigen::Vector3d(start.x(), start.y(), over), r, -1, 0.03),
          WaypointAt(grasp + Eigen::Vector3d(0, 0, above), r, -1, 0.02), WaypointAt(grasp, r, -1, 0.006),
          WaypointAt(grasp, r, 1, 0.01, 8),  // close
          WaypointAt(Eigen::Vector3d(grasp.x(), grasp.y(), carry), r, 1, 0.03)};
}

std::vector<Waypoint> PickPlacePlan(const TaskInstance& env, const PickPlace& p, Operator& op) {
  const Eigen::Vector3d origin = env.world().Pose(p.object).translation().cast<double>();
  const Eigen::Vector3d grasp = origin + p.grasp_offset;
  const Eigen::Vector3d drop = p.place + p.grasp_offset;
  const Eigen::Matrix3d r = TopDown(p.yaw);
  const double above = op.Habit(0.1, 0.16, 0.13), lift = op.Habit(0.12, 0.2, 0.16);
  const double carry = std::max(grasp.z() + lift, drop.z() + p.clearance);
  // A detour sideways on the way, as an operator's path wanders (the diverse one's anew each demo).
  const Eigen::Vector3d mid =
      0.5 * (grasp + drop) + Eigen::Vector3d(op.Habit(-0.06, 0.06, 0.0), op.Habit(-0.06, 0.06, 0.0), 0);
  std::vector<Waypoint> plan = ApproachAndGrasp(env, grasp, r, above, carry);
  for (const Waypoint& w : {WaypointAt(Eigen::Vector3d(mid.x(), mid.y(), carry), r, 1, 0.04),
                            WaypointAt(Eigen::Vector3d(drop.x(), drop.y(), carry), r, 1, 0.015),
                            WaypointAt(drop, r, 1, 0.008), WaypointAt(drop, r, -1, 0.02, 6),  // open
                            WaypointAt(drop + Eigen::Vector3d(0, 0, 0.1), r, -1, 0.03)})
    plan.push_back(w);
  return plan;
}

}  // namespace g2p::tasks
