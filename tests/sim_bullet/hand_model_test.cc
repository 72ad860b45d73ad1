// The hand model's anatomy, and the core's finger curl measured on it (two independent pieces:
// the model is parameterised by flexion angles, the curl is measured from joint positions).
#include <gtest/gtest.h>

#include "core/data/gameplay/finger_curl.h"
#include "sim_bullet/kitchen/hand_model.h"

namespace g2p::kitchen {
namespace {

std::array<float, kJoints * 7> Flat(const std::array<Joint, kJoints>& j) {
  std::array<float, kJoints * 7> out{};
  for (int i = 0; i < kJoints; ++i) {
    const auto& p = j[i].position;
    const auto& q = j[i].orientation;
    const float v[7] = {float(p.x()), float(p.y()), float(p.z()), float(q.w()),
                        float(q.x()), float(q.y()), float(q.z())};
    std::copy(v, v + 7, out.begin() + 7 * i);
  }
  return out;
}

HandPose Curled(double c) {
  HandPose p;
  p.curl.fill(c);
  p.wrist = Eigen::Translation3d(0.3, -0.1, 1.1) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  return p;
}

TEST(HandModel, JointsAreUnitPosesAndBonesKeepTheirLength) {
  const HandModel hand(Side::kRight);
  for (double c : {0.0, 0.4, 1.0}) {
    const auto j = hand.Joints(Curled(c));
    for (const auto& joint : j) EXPECT_NEAR(joint.orientation.norm(), 1.0, 1e-12);
    for (int f = 1; f < 5; ++f)
      for (int b = 0; b < 4; ++b) {
        const int i = 6 + 5 * (f - 1) + b;
        EXPECT_NEAR((j[i + 1].position - j[i].position).norm(), hand.BoneLength(f, b), 1e-12) << f << b;
      }
    EXPECT_NEAR((j[3].position - j[2].position).norm(), hand.BoneLength(0, 0), 1e-12);
  }
}

TEST(HandModel, JointMinusZPointsAlongTheBone) {
  const auto j = HandModel(Side::kLeft).Joints(Curled(0.6));
  for (int i : {7, 8, 12, 17, 22}) {
    const Eigen::Vector3d bone = (j[i + 1].position - j[i].position).normalized();
    EXPECT_GT((j[i].orientation * Eigen::Vector3d(0, 0, -1)).dot(bone), 0.999) << i;
  }
}

TEST(HandModel, OpenHandIsLongFistIsCompact) {
  const HandModel hand(Side::kRight);
  const auto open = hand.Joints(Curled(0.0)), fist = hand.Joints(Curled(1.0));
  const double reach_open = (open[15].position - open[1].position).norm();  // middle tip to wrist
  EXPECT_NEAR(reach_open, 0.19, 0.02);
  EXPECT_LT((fist[10].position - fist[0].position).norm(), 0.06);             // index tip near the palm
  EXPECT_EQ(Flat(hand.Joints(Curled(1.0))), Flat(hand.Joints(Curled(3.0))));  // clamped at the limit
}

TEST(HandModel, LeftMirrorsRight) {
  HandPose p;
  p.curl = {0.3, 0.5, 0.2, 0.7, 0.9};
  const auto r = HandModel(Side::kRight).Joints(p), l = HandModel(Side::kLeft).Joints(p);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_NEAR(l[i].position.x(), -r[i].position.x(), 1e-12);
    EXPECT_NEAR(l[i].position.y(), r[i].position.y(), 1e-12);
    EXPECT_NEAR(l[i].position.z(), r[i].position.z(), 1e-12);
  }
}

TEST(FingerCurl, RisesMonotonicallyWithFlexionFromOpenToFist) {
  const HandModel hand(Side::kRight);
  double previous = -1;
  for (int k = 0; k <= 10; ++k) {
    const auto flat = Flat(hand.Joints(Curled(k / 10.0)));
    const double curl = FingerCurl(flat.data());
    EXPECT_GT(curl, previous) << k;
    previous = curl;
  }
  EXPECT_LT(FingerCurl(Flat(hand.Joints(Curled(0.0))).data()), 0.05);
  EXPECT_GT(previous, 2.0);  // a fist bends each finger by ~275° over three joints
}

}  // namespace
}  // namespace g2p::kitchen
