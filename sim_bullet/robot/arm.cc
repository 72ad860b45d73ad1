// The Panda-like arm: controller, joint servo, gripper and grasp assist.
#include "sim_bullet/robot/arm.h"

#include <Eigen/Dense>
#include <algorithm>

namespace g2p::robot {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

const Eigen::Vector3f kHandHalf(0.03f, 0.1f, 0.025f), kFingerHalf(0.01f, 0.006f, 0.025f);
constexpr double kHandBehindTcp = 0.075;  // m from the TCP back along the fingers to the hand's centre
constexpr double kServoGain = 25.0;       // 1/s: joint error closed per second
constexpr double kMaxJointSpeed = 2.0;    // rad/s

Eigen::Isometry3f F(const Isometry3d& t) {
  return t.cast<float>();
}

}  // namespace

PandaArm::PandaArm(kitchen::KitchenWorld& world, const Isometry3d& base, const Joints& q0)
    : world_(world), base_(base), q_(q0), q_target_(q0) {
  hand_box_ = world_.AddKinematicBox(kHandHalf);
  for (int& f : finger_box_) f = world_.AddKinematicBox(kFingerHalf);
  hand_mesh_ = render::Box(kHandHalf);
  finger_mesh_ = render::Box(kFingerHalf);
  // Links: a cylinder between consecutive joint origins (fixed lengths on a serial chain).
  const auto frames = PandaFrames(q0);
  Vector3d prev = Vector3d::Zero();
  for (int i = 0; i <= kArmJoints; ++i) {
    const Vector3d p = frames[i].translation();
    const double len = (p - prev).norm();
    if (len > 0.02 && i < kArmJoints) {
      link_meshes_.push_back(render::Cylinder(0.045f, static_cast<float>(len / 2), 16));
      // In frame i−1 (or the base), the segment runs from its origin to p: express it there.
      const Isometry3d parent = i == 0 ? Isometry3d::Identity() : frames[i - 1];
      const Vector3d a = parent.inverse() * prev, b = parent.inverse() * p;
      Isometry3d pose = Isometry3d::Identity();
      pose.translation() = 0.5 * (a + b);
      pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), (b - a).normalized()).toRotationMatrix();
      link_parts_.push_back({i - 1, pose});
    }
    prev = p;
  }
  PlaceBoxes();
}

void PandaArm::Command(const Action& a) {
  const Isometry3d now = PandaTcp(q_);  // base frame
  Isometry3d goal = now;
  Vector3d dp, dr;
  for (int k = 0; k < 3; ++k) {
    dp[k] = std::clamp(a[k], -1.0, 1.0) * kMaxStepM;
    dr[k] = std::clamp(a[3 + k], -1.0, 1.0) * kMaxStepRad;
  }
  goal.translation() += base_.linear().transpose() * dp;  // actions are in the world frame's axes
  const Vector3d dr_base = base_.linear().transpose() * dr;
  if (dr_base.norm() > 1e-12) goal.linear() = Eigen::AngleAxisd(dr_base.norm(), dr_base.normalized()) * now.linear();
  q_target_ = SolvePandaIk(q_, goal, 20).q;
  const bool close = a[6] > 0;
  if (!close && grasped_ >= 0) {
    world_.Release(grasped_);
    grasped_ = -1;
  }
  closing_ = close;
}

void PandaArm::Step(double dt) {
  const Joints dq = (kServoGain * (q_target_ - q_)).cwiseMax(-kMaxJointSpeed).cwiseMin(kMaxJointSpeed) * dt;
  q_ += dq;
  if (closing_) {
    // Both pads on one object, pressing across the closing direction (fingertips resting on a
    // top face do not count): the grasp assist attaches it and the fingers stop there.
    const Eigen::Vector3f closing = Tcp().linear().col(1).cast<float>();
    if (grasped_ < 0)
      for (int o = 0; o < world_.objects(); ++o)
        if (world_.BoxTouches(finger_box_[0], o, closing, 0.7f) &&
            world_.BoxTouches(finger_box_[1], o, closing, 0.7f)) {
          grasped_ = o;
          grip_ = Tcp().inverse() * world_.Pose(o).cast<double>();
          break;
        }
    if (grasped_ < 0) width_ = std::max(0.0, width_ - kFingerSpeed * dt);
  } else {
    width_ = std::min(kMaxGripperWidth, width_ + kFingerSpeed * dt);
  }
  PlaceBoxes();
  if (grasped_ >= 0) world_.Hold(grasped_, F(Tcp() * grip_));
}

Isometry3d PandaArm::Tcp() const {
  return base_ * PandaTcp(q_);
}

void PandaArm::PlaceBoxes() {
  const Isometry3d tcp = Tcp();
  world_.MoveKinematic(hand_box_, F(tcp * Eigen::Translation3d(0, 0, -kHandBehindTcp)));
  for (int s = 0; s < 2; ++s) {
    const double side = (s == 0 ? 1 : -1) * (width_ / 2 + kFingerHalf.y());
    world_.MoveKinematic(finger_box_[s], F(tcp * Eigen::Translation3d(0, side, 0)));
  }
}

std::vector<render::Instance> PandaArm::Instances() const {
  std::vector<render::Instance> out;
  const auto frames = PandaFrames(q_);
  for (size_t k = 0; k < link_parts_.size(); ++k) {
    const auto& [frame, pose] = link_parts_[k];
    const Isometry3d parent = frame < 0 ? Isometry3d::Identity() : frames[frame];
    out.push_back({&link_meshes_[k], F(base_ * parent * pose), Eigen::Vector3f(0.92f, 0.92f, 0.94f),
                   2000 + static_cast<int32_t>(k)});
  }
  const Isometry3d tcp = Tcp();
  out.push_back(
      {&hand_mesh_, F(tcp * Eigen::Translation3d(0, 0, -kHandBehindTcp)), Eigen::Vector3f(0.25f, 0.25f, 0.27f), 2100});
  for (int s = 0; s < 2; ++s) {
    const double side = (s == 0 ? 1 : -1) * (width_ / 2 + kFingerHalf.y());
    out.push_back(
        {&finger_mesh_, F(tcp * Eigen::Translation3d(0, side, 0)), Eigen::Vector3f(0.3f, 0.3f, 0.32f), 2101 + s});
  }
  return out;
}

}  // namespace g2p::robot
