// The learners' Frame built from a demos file: every field from its step, proprio in the
// documented order.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/util/check.h"
#include "learners/policy/frame.h"
#include "tests/testing/demos.h"

namespace g2p::learners {
namespace {

TEST(Frame, FromADemoStepHoldsThatStep) {
  const DemosFile f = testing::SmallDemos(2, 20, 8);
  const Demo& d = f.demos[1];
  const Frame x = FrameFromDemo(d, 7, "put the bowl on the plate");
  EXPECT_EQ(x.instruction, "put the bowl on the plate");
  EXPECT_EQ(x.image_size, 8);
  ASSERT_EQ(x.policy_rgb.size(), 8u * 8 * 3);
  EXPECT_EQ(x.policy_rgb[0], d.agentview_rgb[7 * 192]);
  EXPECT_EQ(x.wrist_rgb[5], d.eye_in_hand_rgb[7 * 192 + 5]);
  EXPECT_EQ(x.ee_pos[2], d.ee_pos[7 * 3 + 2]);
  EXPECT_EQ(x.joints[6], d.joint_states[7 * 7 + 6]);
  const auto p = Proprio(x);
  EXPECT_EQ(p[0], x.ee_pos[0]);
  EXPECT_EQ(p[9], x.gripper[0]);
  EXPECT_EQ(p[11], x.joints[0]);
  EXPECT_EQ(p[17], x.joints[6]);
  EXPECT_THROW(FrameFromDemo(d, 20, ""), Error);
}

// Rodrigues' formula written out, independent of Eigen's AngleAxis.
std::array<double, 9> Rodrigues(std::array<double, 3> w) {
  const double t = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  const double x = w[0] / t, y = w[1] / t, z = w[2] / t, c = std::cos(t), s = std::sin(t), v = 1 - c;
  return {c + x * x * v,     x * y * v - z * s, x * z * v + y * s,  // row-major
          y * x * v + z * s, c + y * y * v,     y * z * v - x * s,
          z * x * v - y * s, z * y * v + x * s, c + z * z * v};
}

TEST(Frame, OrientationIsTheRotationsFirstTwoColumns) {
  Frame f;
  f.ee_ori = {0.3, -1.2, 2.1};
  const auto p = Proprio(f);
  const auto r = Rodrigues(f.ee_ori);
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[3 + 3 * c + k], r[3 * k + c], 1e-12) << c << k;
}

TEST(Frame, OrientationIsContinuousWhereAxisAngleFlips) {
  // A fingers-down hand: 180° about a horizontal axis. Just below π and just past it (recorded as
  // the opposite axis, just below π) the axis-angle vectors are 2π apart; the proprio is not.
  const double a = 3.14, b = 2 * std::numbers::pi - 3.145;
  Frame below, past;
  below.ee_ori = {a, 0, 0};
  past.ee_ori = {-b, 0, 0};
  const auto p = Proprio(below), q = Proprio(past);
  double gap = 0;
  for (int k = 3; k < 9; ++k) gap = std::max(gap, std::abs(p[k] - q[k]));
  EXPECT_LT(gap, 0.01);
  EXPECT_GT(std::abs(below.ee_ori[0] - past.ee_ori[0]), 6.0);
}

}  // namespace
}  // namespace g2p::learners
