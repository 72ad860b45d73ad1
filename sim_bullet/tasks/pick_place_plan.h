// The waypoint plan shared by every pick-and-place-shaped task: over the grasp, down, close,
// lift, carry (via a per-demo detour), down onto the place, open, up.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/random/rng.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {

struct PickPlace {
  int object = -1;
  Eigen::Vector3d grasp_offset = Eigen::Vector3d::Zero();  // TCP − object origin at the grasp (world axes)
  double yaw = 0;                                          // closing direction of the top-down grasp
  Eigen::Vector3d place = Eigen::Vector3d::Zero();         // where the object's origin should end up
  double clearance = 0.06;                                 // carried this far above the place
};

std::vector<Waypoint> PickPlacePlan(const TaskInstance& env, const PickPlace& p, Operator& op);

Waypoint WaypointAt(const Eigen::Vector3d& p, const Eigen::Matrix3d& r, double gripper, double tolerance = 0.012,
                    int settle = 0);
// The start of every plan: up from where the hand is, over the grasp, down, close, lift to `carry`.
std::vector<Waypoint> ApproachAndGrasp(const TaskInstance& env, const Eigen::Vector3d& grasp, const Eigen::Matrix3d& r,
                                       double above, double carry);

}  // namespace g2p::tasks
