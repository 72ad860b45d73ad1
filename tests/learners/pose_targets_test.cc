// Pose targets against an independent computation: the chordal mean of rotations about one axis
// is the rotation by their mean angle; the reference survives a float buffer.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "learners/policy/pose_targets.h"

namespace g2p::learners {
namespace {

TEST(PoseTargets, ChordalMeanOfRotationsAboutOneAxisIsTheMeanAngle) {
  std::vector<Eigen::Matrix3d> r;
  for (double a : {0.1, 0.3, 0.5}) r.push_back(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  // Σ R about z: cos terms sum to Σcos a, sin terms to Σsin a; the nearest rotation has the angle
  // atan2(Σ sin, Σ cos), which for symmetric angles is the middle one.
  const Eigen::Matrix3d m = PoseTargets::ChordalMean(r);
  EXPECT_NEAR(std::atan2(m(1, 0), m(0, 0)), std::atan2(std::sin(0.1) + std::sin(0.3) + std::sin(0.5),
                                                       std::cos(0.1) + std::cos(0.3) + std::cos(0.5)), 1e-12);
  EXPECT_NEAR(m.determinant(), 1.0, 1e-12);
}

TEST(PoseTargets, OrientationTargetsAreContinuousForAFingersDownHand) {
  // Fingers down: 180° about x. Two nearby hands whose recorded axis-angles are 2π apart.
  const PoseTargets t(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix());
  const Action zero{};
  const Action a = t.ToTarget(zero, {0, 0, 0}, {3.14, 0, 0}), b = t.ToTarget(zero, {0, 0, 0}, {-(2 * M_PI - 3.145), 0, 0});
  for (int k = 3; k < 6; ++k) EXPECT_NEAR(a[k], b[k], 0.01) << k;
}

TEST(PoseTargets, TheReferenceBufferRoundTrips) {
  PoseReference p;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.Set(r);
  EXPECT_LT((p.targets().reference() - r).norm(), 1e-6);
  EXPECT_NEAR(p.targets().reference().determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace g2p::learners
