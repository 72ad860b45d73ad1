// The Ceres palm fit's conventions: noise-free rigid joints at a known pose are a fixed point.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/gameplay/palm_refinement.h"

namespace g2p {
namespace {

TEST(PalmRefinement, ExactRigidJointsComeBackUnchanged) {
  // Seven rigid points in the palm frame (as the fit uses), placed by a known pose per frame.
  const std::array<Eigen::Vector3d, 7> local = {Eigen::Vector3d(0, 0, 0), {-0.004, 0, 0.055}, {0.016, -0.01, 0.04},
                                                {0.018, 0, 0.035},        {0, 0.002, 0.035},  {-0.017, 0, 0.035},
                                                {-0.031, -0.002, 0.035}};
  const std::array<int, 7> index = {0, 1, 2, 6, 11, 16, 21};
  HandStream h;
  const int T = 40;
  h.joints.assign(T * kHandJoints * 7, 0.0f);
  h.tracked.assign(T, 1);
  for (int t = 0; t < T; ++t) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.02 * t, Eigen::Vector3d(1, 2, 3).normalized()) *
                               Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d p(0.3 + 0.01 * t, -0.1, 1.0);
    for (int k = 0; k < 7; ++k) {
      const Eigen::Vector3d x = q * local[k] + p;
      float* j = &h.joints[(t * kHandJoints + index[k]) * 7];
      const float v[7] = {float(x.x()), float(x.y()), float(x.z()), float(q.w()),
                          float(q.x()), float(q.y()), float(q.z())};
      std::copy(v, v + 7, j);
    }
  }
  const HandTemplate tmpl = BuildHandTemplate(h);
  ASSERT_TRUE(tmpl.valid);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR((Eigen::Vector3d(tmpl.points[k].data()) - local[k]).norm(), 0.0, 1e-5) << k;
  const auto refined = RefinePalm(h, 20, tmpl);
  const float* raw = &h.joints[20 * kHandJoints * 7];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(refined[i], raw[i], 2e-5);
  const Eigen::Quaterniond a(refined[3], refined[4], refined[5], refined[6]), b(raw[3], raw[4], raw[5], raw[6]);
  EXPECT_LT(a.normalized().angularDistance(b.normalized()), 1e-4);
}

}  // namespace
}  // namespace g2p
