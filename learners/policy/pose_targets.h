// Actions as pose targets: a recorded Δ action (core/data/io/demos.h) becomes where it sent the hand —
// position ee_pos + Δxyz·5 cm, orientation Exp(Δrot·0.5 rad)·R — and a predicted target becomes
// the Δ from where the hand is when it is executed. Position rather than velocity control (Chi et
// al., Diffusion Policy, §V): an error of one step is corrected by the next instead of being
// integrated, even within an open-loop chunk.
//
// A target orientation is stored as log(Refᵀ R*), an axis-angle vector relative to a reference
// orientation (the chordal mean of the training targets): continuous wherever the targets stay
// within a half turn of it, unlike the world-frame axis-angle of a fingers-down hand, which sits
// at π and flips sign.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/data/io/demos.h"
#include "core/nn/module.h"

namespace g2p::learners {

// The hand's rotation matrix from the recorded axis-angle ee_ori (proprio's and the targets').
Eigen::Matrix3d HandRotation(const std::array<double, 3>& ee_ori);

class PoseTargets {
 public:
  PoseTargets() = default;
  explicit PoseTargets(const Eigen::Matrix3d& reference) : reference_(reference) {}

  // The chordal L2 mean of rotations: the rotation nearest (Frobenius) to their average.
  static Eigen::Matrix3d ChordalMean(const std::vector<Eigen::Matrix3d>& rotations);
  // Where a recorded action sent the hand: its target orientation, world frame.
  static Eigen::Matrix3d TargetRotation(const Action& delta, const std::array<double, 3>& ee_ori);

  Action ToTarget(const Action& delta, const std::array<double, 3>& ee_pos, const std::array<double, 3>& ee_ori) const;
  // The Δ command to a target from the hand's pose, clipped to the action range; gripper as is.
  Action ToCommand(const Action& target, const std::array<double, 3>& ee_pos,
                   const std::array<double, 3>& ee_ori) const;

  const Eigen::Matrix3d& reference() const { return reference_; }

 private:
  Eigen::Matrix3d reference_ = Eigen::Matrix3d::Identity();
};

// The reference orientation as a checkpoint buffer ("rotation", 3×3), fitted on training demos.
class PoseReference final : public Module {
 public:
  PoseReference() : rotation_(RegisterBuffer("rotation", Tensor::Zeros({3, 3}))) { Set(Eigen::Matrix3d::Identity()); }
  // The chordal mean of every target orientation of the demos' recorded actions.
  void Fit(const std::vector<Demo>& demos);
  void Set(const Eigen::Matrix3d& r);
  PoseTargets targets() const;

 private:
  Tensor rotation_;
};

}  // namespace g2p::learners
