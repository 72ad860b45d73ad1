// The Panda-like arm: kinematics against Franka's published zero pose and finite differences,
// IK against forward kinematics, the controller's action scaling, the grasp assist's rule.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/random/rng.h"
#include "sim_bullet/robot/arm.h"
#include "sim_bullet/robot/panda.h"
#include "tests/testing/kitchen.h"

namespace g2p::robot {
namespace {

TEST(Panda, ZeroPoseMatchesFrankasPublishedFlange) {
  // Franka's documentation: at q = 0 the flange sits at (0.088, 0, 0.926) pointing down; the
  // hand's TCP is 0.1034 m further along the flange axis.
  const Eigen::Isometry3d tcp = PandaTcp(Joints::Zero());
  EXPECT_NEAR((tcp.translation() - Eigen::Vector3d(0.088, 0, 0.926 - kFlangeToTcp)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((tcp.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-9);
}

TEST(Panda, JacobianMatchesFiniteDifferences) {
  Rng rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    Joints q;
    for (int i = 0; i < kArmJoints; ++i) q[i] = rng.Uniform(PandaLimits().lower[i], PandaLimits().upper[i]);
    const auto j = PandaJacobian(q);
    const double h = 1e-6;
    for (int i = 0; i < kArmJoints; ++i) {
      Joints a = q, b = q;
      a[i] += h;
      b[i] -= h;
      const Eigen::Isometry3d ta = PandaTcp(a), tb = PandaTcp(b);
      const Eigen::Vector3d dv = (ta.translation() - tb.translation()) / (2 * h);
      const Eigen::AngleAxisd dr(ta.linear() * tb.linear().transpose());
      const Eigen::Vector3d dw = dr.angle() * dr.axis() / (2 * h);
      EXPECT_NEAR((j.col(i).head<3>() - dv).norm(), 0.0, 1e-6) << "joint " << i;
      EXPECT_NEAR((j.col(i).tail<3>() - dw).norm(), 0.0, 1e-6) << "joint " << i;
    }
  }
}

TEST(Panda, IkReachesPosesOfRandomConfigurationsWithinTheLimits) {
  Rng rng(8);
  int solved = 0;
  for (int trial = 0; trial < 20; ++trial) {
    // A configuration near home (the working region), its TCP as the target, solved from home.
    Joints q = PandaHome();
    for (int i = 0; i < kArmJoints; ++i) q[i] += rng.Uniform(-0.4, 0.4);
    q = q.cwiseMax(PandaLimits().lower).cwiseMin(PandaLimits().upper);
    const IkResult r = SolvePandaIk(PandaHome(), PandaTcp(q), 200);
    EXPECT_TRUE((r.q.array() >= PandaLimits().lower.array()).all() &&
                (r.q.array() <= PandaLimits().upper.array()).all());
    solved += r.position_error < 1e-3 && r.rotation_error < 1e-2;
  }
  EXPECT_GE(solved, 19);
}

TEST(Arm, ActionsMoveTheTcpByTheirScaleAndZeroHoldsStill) {
  const kitchen::Layout& l = kitchen::FindLayout("galley");
  kitchen::KitchenWorld w(l, {testing::At("cup", l.spawn_points[0] + Eigen::Vector3f(0, 0, 0.005f))});
  PandaArm arm(w, Eigen::Isometry3d(Eigen::Translation3d(-1.0, -1.0, 0.9)));
  auto step = [&](const Action& a) {
    arm.Command(a);
    for (int k = 0; k < 6; ++k) {
      arm.Step(1.0 / 120);
      w.Step(1.0 / 120);
    }
  };
  const Eigen::Vector3d start = arm.Tcp().translation();
  for (int k = 0; k < 20; ++k) step({0, 0, 0, 0, 0, 0, -1});
  EXPECT_LT((arm.Tcp().translation() - start).norm(), 1e-3);
  for (int k = 0; k < 10; ++k) step({0.5, 0, 0, 0, 0, 0, -1});  // 2.5 cm a step for 10 steps
  const Eigen::Vector3d moved = arm.Tcp().translation() - start;
  EXPECT_GT(moved.x(), 0.18);  // the servo lags a little behind the 25 cm commanded
  EXPECT_LT(moved.x(), 0.26);
  EXPECT_LT(std::hypot(moved.y(), moved.z()), 0.01);
}

TEST(Arm, TheGraspAssistNeedsBothFingersOnTheObject) {
  const kitchen::Layout& l = kitchen::FindLayout("galley");
  const Eigen::Vector3f spot = l.spawn_points[4];
  kitchen::KitchenWorld w(l, {testing::At("cream_cheese", spot + Eigen::Vector3f(0, 0, 0.002f))});
  w.Step(0.3);
  // The base placed so the home TCP is 12 cm over the cheese, fingers across its short side.
  const Eigen::Isometry3d home = PandaTcp(PandaHome());
  const Eigen::Vector3d target = spot.cast<double>() + Eigen::Vector3d(0, 0, 0.14);
  Eigen::Isometry3d base(Eigen::Translation3d(target - home.translation()));
  PandaArm arm(w, base);
  auto step = [&](const Action& a) {
    arm.Command(a);
    for (int k = 0; k < 6; ++k) {
      arm.Step(1.0 / 120);
      w.Step(1.0 / 120);
    }
  };
  // Closing in the air above the cheese: no finger touches, nothing is grasped.
  for (int k = 0; k < 10; ++k) step({0, 0, 0, 0, 0, 0, 1});
  EXPECT_EQ(arm.grasped(), -1);
  EXPECT_NEAR(arm.width(), 0.0, 1e-9);
  // Open, back down around it, close: both pads touch, the cheese is held and lifts with the hand.
  for (int k = 0; k < 10; ++k) step({0, 0, 0, 0, 0, 0, -1});
  for (int k = 0; k < 30 && arm.Tcp().translation().z() > spot.z() + 0.022; ++k)
    step({0, 0, std::max(-0.3, (spot.z() + 0.02 - arm.Tcp().translation().z()) / kMaxStepM), 0, 0, 0, -1});
  for (int k = 0; k < 10; ++k) step({0, 0, 0, 0, 0, 0, 1});
  EXPECT_EQ(arm.grasped(), 0);
  for (int k = 0; k < 6; ++k) step({0, 0, 0.6, 0, 0, 0, 1});
  EXPECT_GT(w.Pose(0).translation().z(), spot.z() + 0.1f);
  step({0, 0, 0, 0, 0, 0, -1});  // opening lets go
  EXPECT_EQ(arm.grasped(), -1);
}

}  // namespace
}  // namespace g2p::robot
