// The learners' Frame built from a demos file: every field from its step, proprio in the
// documented order.
#include <gtest/gtest.h>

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
  EXPECT_EQ(p[3], x.ee_ori[0]);
  EXPECT_EQ(p[6], x.gripper[0]);
  EXPECT_EQ(p[8], x.joints[0]);
  EXPECT_EQ(p[14], x.joints[6]);
  EXPECT_THROW(FrameFromDemo(d, 20, ""), Error);
}

}  // namespace
}  // namespace g2p::learners
