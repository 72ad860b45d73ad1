// Frames from demos.
#include "learners/policy/frame.h"

#include <algorithm>

#include "core/util/check.h"
#include "learners/policy/pose_targets.h"

namespace g2p::learners {

std::array<double, kProprioDim> Proprio(const Frame& f) {
  std::array<double, kProprioDim> p{};
  auto out = std::copy(f.ee_pos.begin(), f.ee_pos.end(), p.begin());
  const Eigen::Matrix3d r = HandRotation(f.ee_ori);
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < 3; ++k) *out++ = r(k, c);
  out = std::copy(f.gripper.begin(), f.gripper.end(), out);
  std::copy(f.joints.begin(), f.joints.end(), out);
  return p;
}

Frame FrameFromDemo(const Demo& d, int64_t t, const std::string& instruction, bool privileged) {
  G2P_CHECK(t >= 0 && t < d.steps, t, d.steps);
  G2P_CHECK(d.joints == kJoints, d.joints);
  Frame f;
  f.instruction = instruction;
  if (!d.agentview_rgb.empty()) {
    const int64_t n = d.image_size * d.image_size * 3;
    f.image_size = d.image_size;
    f.policy_rgb.assign(d.agentview_rgb.begin() + t * n, d.agentview_rgb.begin() + (t + 1) * n);
    f.wrist_rgb.assign(d.eye_in_hand_rgb.begin() + t * n, d.eye_in_hand_rgb.begin() + (t + 1) * n);
  }
  std::copy_n(&d.ee_pos[t * 3], 3, f.ee_pos.begin());
  std::copy_n(&d.ee_ori[t * 3], 3, f.ee_ori.begin());
  std::copy_n(&d.gripper_states[t * 2], 2, f.gripper.begin());
  std::copy_n(&d.joint_states[t * kJoints], kJoints, f.joints.begin());
  if (privileged) f.privileged_state.assign(d.states.begin() + t * d.state_dim, d.states.begin() + (t + 1) * d.state_dim);
  return f;
}

}  // namespace g2p::learners
