// An anatomical model of one hand that yields the 26 OpenXR XR_EXT_hand_tracking joint poses
// (0 palm, 1 wrist, 2–5 thumb metacarpal…tip, 6–10 index metacarpal…tip, 11–15 middle,
// 16–20 ring, 21–25 little) from a wrist pose and per-finger flexion and spread. Bone lengths
// follow adult hand anthropometry scaled by `size`; joint angles are clamped to anatomical
// limits. Hand frame: +x toward the thumb side for the right hand (mirrored for the left),
// +y dorsal (back of the hand), −z toward the fingertips (OpenXR's joint convention).
#pragma once

#include <Eigen/Geometry>
#include <array>

namespace g2p::kitchen {

inline constexpr int kJoints = 26;

struct Joint {
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;  // joint frame → world, −z along the bone toward the tip
};

enum class Side { kLeft = 0, kRight = 1 };

struct HandPose {
  Eigen::Isometry3d wrist = Eigen::Isometry3d::Identity();  // hand frame → world
  std::array<double, 5> curl{};                             // thumb, index, middle, ring, little; 0 open … 1 fist
  std::array<double, 5> spread{};                           // abduction, −1 … 1 of each finger's range
};

struct HandShape {
  double size = 1.0;  // 1 = an adult hand ~19 cm wrist to middle fingertip
};

class HandModel {
 public:
  HandModel(Side side, HandShape shape = {});
  std::array<Joint, kJoints> Joints(const HandPose& pose) const;
  Side side() const { return side_; }
  // Rest bone length from joint i to i+1 within a finger chain (metres), for tests and noise models.
  double BoneLength(int finger, int bone) const;

 private:
  Side side_;
  double size_;
};

}  // namespace g2p::kitchen
