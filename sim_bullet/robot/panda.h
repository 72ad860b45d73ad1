// Franka Emika Panda kinematics: the published modified-DH table (Craig's convention, as in
// Franka's documentation), joint limits, forward kinematics to the tool centre point between
// the finger pads, the geometric Jacobian, and damped-least-squares IK that respects the limits.
// Everything is in the robot's base frame.
#pragma once

#include <Eigen/Geometry>
#include <array>

namespace g2p::robot {

inline constexpr int kArmJoints = 7;
using Joints = Eigen::Matrix<double, kArmJoints, 1>;

struct JointLimits {
  Joints lower, upper;
};
const JointLimits& PandaLimits();
// robosuite's Panda start: elbow up, gripper pointing down in front of the base.
Joints PandaHome();

inline constexpr double kFlangeToTcp = 0.1034;    // m, flange to the middle of the finger pads
inline constexpr double kMaxGripperWidth = 0.08;  // m between the fingers

// frames[i]: base → joint i+1's frame (its z is the joint axis), i = 0..6; frames[7]: the TCP
// (z along the fingers, y the closing direction).
std::array<Eigen::Isometry3d, kArmJoints + 1> PandaFrames(const Joints& q);
Eigen::Isometry3d PandaTcp(const Joints& q);
Eigen::Matrix<double, 6, kArmJoints> PandaJacobian(const Joints& q);  // rows: linear, angular

struct IkResult {
  Joints q;
  double position_error = 0, rotation_error = 0;  // m, rad at the end
};
// From `seed`, toward `target` (base → TCP): damped least squares, joints clamped to their
// limits every iteration, a null-space pull toward `seed` so the arm does not wander.
IkResult SolvePandaIk(const Joints& seed, const Eigen::Isometry3d& target, int iterations = 30);

}  // namespace g2p::robot
