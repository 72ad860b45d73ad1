// LIBERO's On predicate.
#include "sim_bullet/tasks/predicates.h"

namespace g2p::tasks {

bool OnObject(const kitchen::KitchenWorld& w, int a, int b) {
  if (a < 0 || b < 0 || w.held(a)) return false;
  const Eigen::Vector3f pa = w.Pose(a).translation(), pb = w.Pose(b).translation();
  return pb.z() <= pa.z() && (pa - pb).head<2>().norm() < 0.03f && w.ObjectsTouch(a, b);
}

bool OnSite(const kitchen::KitchenWorld& w, int a, const Eigen::Vector3d& top, const Eigen::Vector2d& half_xy,
            const std::string& fixture) {
  if (a < 0 || w.held(a)) return false;
  const Eigen::Vector3d p = w.Pose(a).translation().cast<double>() - top;
  return std::abs(p.x()) <= half_xy.x() && std::abs(p.y()) <= half_xy.y() && p.z() >= -0.005 && p.z() <= 0.10 &&
         w.TouchesFixture(a, fixture);
}

}  // namespace g2p::tasks
