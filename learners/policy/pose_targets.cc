// Δ actions to pose targets and back.
#include "learners/policy/pose_targets.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>

namespace g2p::learners {
namespace {

Eigen::Matrix3d Exp(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a > 0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

Eigen::Vector3d Log(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

}  // namespace

Eigen::Matrix3d HandRotation(const std::array<double, 3>& ee_ori) { return Exp({ee_ori[0], ee_ori[1], ee_ori[2]}); }

Eigen::Matrix3d PoseTargets::ChordalMean(const std::vector<Eigen::Matrix3d>& rotations) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& r : rotations) sum += r;
  if (rotations.empty()) return Eigen::Matrix3d::Identity();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;  // a rotation, not a reflection
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Eigen::Matrix3d PoseTargets::TargetRotation(const Action& d, const std::array<double, 3>& ee_ori) {
  // As the arm applies a command: the Δ rotation about world axes, before the current one.
  return Exp(Eigen::Vector3d(d[3], d[4], d[5]) * kActionRadiansPerUnit) * HandRotation(ee_ori);
}

Action PoseTargets::ToTarget(const Action& d, const std::array<double, 3>& ee_pos,
                             const std::array<double, 3>& ee_ori) const {
  Action t = d;
  for (int k = 0; k < 3; ++k) t[k] = ee_pos[k] + d[k] * kActionMetresPerUnit;
  const Eigen::Vector3d w = Log(reference_.transpose() * TargetRotation(d, ee_ori));
  for (int k = 0; k < 3; ++k) t[3 + k] = w[k];
  return t;
}

Action PoseTargets::ToCommand(const Action& t, const std::array<double, 3>& ee_pos,
                              const std::array<double, 3>& ee_ori) const {
  Action a = t;
  for (int k = 0; k < 3; ++k) a[k] = std::clamp((t[k] - ee_pos[k]) / kActionMetresPerUnit, -1.0, 1.0);
  const Eigen::Matrix3d target = reference_ * Exp({t[3], t[4], t[5]});
  const Eigen::Vector3d dr = Log(target * HandRotation(ee_ori).transpose()) / kActionRadiansPerUnit;
  for (int k = 0; k < 3; ++k) a[3 + k] = std::clamp(dr[k], -1.0, 1.0);
  return a;
}

void PoseReference::Fit(const std::vector<Demo>& demos) {
  std::vector<Eigen::Matrix3d> targets;
  for (const Demo& d : demos)
    for (int64_t t = 0; t < d.steps; ++t) {
      Action a;
      std::copy_n(&d.actions[t * kActionDim], kActionDim, a.begin());
      targets.push_back(PoseTargets::TargetRotation(a, {d.ee_ori[t * 3], d.ee_ori[t * 3 + 1], d.ee_ori[t * 3 + 2]}));
    }
  Set(PoseTargets::ChordalMean(targets));
}

void PoseReference::Set(const Eigen::Matrix3d& r) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rotation_.data()[i * 3 + j] = static_cast<float>(r(i, j));
}

PoseTargets PoseReference::targets() const {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = rotation_.data()[i * 3 + j];
  // Stored as float: re-orthonormalise so Refᵀ·R stays a rotation to double precision.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return PoseTargets(svd.matrixU() * svd.matrixV().transpose());
}

}  // namespace g2p::learners
