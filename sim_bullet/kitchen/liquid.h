// The paper's volume-conserving liquid abstraction (Sec. III-B): each container holds a volume
// V = ℓ·C (fill ℓ ∈ [0, 1], capacity C). A tilted container pours once its tilt passes the
// fill-dependent angle at which liquid reaches the rim; what it pours lands in the container
// whose opening is under the spout, or is spilled. A ladle's head is a small container: dipped
// below a liquid surface it scoops, tilted it pours. Volumes are kept in double precision and
// every transfer moves the same amount out of one place and into another, so
// Σ volumes + spilled is conserved (tested).
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "sim_bullet/kitchen/world.h"

namespace g2p::kitchen {

class Liquids {
 public:
  explicit Liquids(const KitchenWorld& world);

  bool is_container(int i) const { return containers_[i].capacity_ml > 0; }
  double capacity_ml(int i) const { return containers_[i].capacity_ml; }
  double volume_ml(int i) const { return containers_[i].volume_ml; }
  double fill(int i) const;  // ℓ = V / C, NaN for non-containers
  void Set(int i, double volume_ml);
  double spilled_ml() const { return spilled_ml_; }
  double total_ml() const;                                            // Σ V + spilled
  double inflow_ml(int i) const { return containers_[i].inflow_ml; }  // received since the start

  // The tilt (radians) at which liquid at fill ℓ reaches the rim of container i.
  double PourAngle(int i, double fill) const;
  // Advances pouring and scooping by dt seconds from the world's current poses.
  void Step(const KitchenWorld& world, double dt);

 private:
  struct Container {
    double capacity_ml = 0, volume_ml = 0, inflow_ml = 0;
    Eigen::Vector3f opening = Eigen::Vector3f::Zero();  // centre of the opening's base, object frame
    float rim_radius = 0, height = 0;
  };
  struct Frame {
    Eigen::Vector3f base, up;  // world: centre of the container's floor, its axis
  };
  Frame WorldFrame(const KitchenWorld& w, int i) const;
  int Receiver(const KitchenWorld& w, int from, const Eigen::Vector3f& spout) const;
  void Move(int from, int to, double ml);  // to = −1: spilled

  std::vector<Container> containers_;
  double spilled_ml_ = 0;
};

}  // namespace g2p::kitchen
