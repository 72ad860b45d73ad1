// A Panda-like arm in a kitchen world, driven like LIBERO's robosuite controller: OSC_POSE-style
// delta actions at 20 Hz (Δxyz in ±1 → ±5 cm, Δaxis-angle in ±1 → ±0.5 rad, in the base frame,
// gripper −1 open / +1 close), turned into joint targets by IK and tracked by a joint-space
// servo (proportional, velocity-limited) at the physics rate.
//
// What is simulated and what is not: the hand and the two fingers are kinematic Bullet boxes
// that push objects; the arm's links are drawn but do not collide (the demonstrators keep
// clear of the scene). The grasp assist: when the gripper is closing and *both* fingers' pads
// touch the same object (contact normals within 45° of the closing direction), the object is
// attached to the hand until the gripper opens. It is the same
// for every policy, scripted or learned.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "core/data/io/demos.h"
#include "sim_bullet/kitchen/world.h"
#include "sim_bullet/render/mesh.h"
#include "sim_bullet/robot/panda.h"

namespace g2p::robot {

using Action = g2p::Action;  // core/data/io/demos.h

inline constexpr double kControlHz = 20.0;
inline constexpr double kMaxStepM = g2p::kActionMetresPerUnit, kMaxStepRad = g2p::kActionRadiansPerUnit;
inline constexpr double kFingerSpeed = 0.2;                   // m/s of opening width

class PandaArm {
 public:
  PandaArm(kitchen::KitchenWorld& world, const Eigen::Isometry3d& base, const Joints& q0 = PandaHome());

  void Command(const Action& action);  // once per control step
  void Step(double dt);                // at the physics rate, before the world steps

  Eigen::Isometry3d Tcp() const;  // world
  const Eigen::Isometry3d& base() const { return base_; }
  const Joints& q() const { return q_; }
  double width() const { return width_; }
  int grasped() const { return grasped_; }  // object index, or −1
  // The fingers' contact point with what they hold: the middle of the pads, world.
  Eigen::Vector3d PadCentre() const { return Tcp().translation(); }
  std::vector<render::Instance> Instances() const;  // links, hand and fingers, ids 2000+

 private:
  void PlaceBoxes();
  kitchen::KitchenWorld& world_;
  Eigen::Isometry3d base_;
  Joints q_, q_target_;
  double width_ = kMaxGripperWidth;
  bool closing_ = false;
  int grasped_ = -1;
  Eigen::Isometry3d grip_ = Eigen::Isometry3d::Identity();  // object pose in the TCP frame while grasped
  int hand_box_ = -1, finger_box_[2] = {-1, -1};
  std::vector<render::Mesh> link_meshes_;
  std::vector<std::pair<int, Eigen::Isometry3d>> link_parts_;  // (frame index, mesh pose in that frame)
  render::Mesh hand_mesh_, finger_mesh_;
};

}  // namespace g2p::robot
