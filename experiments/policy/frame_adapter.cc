// Observation → Frame.
#include "experiments/policy/frame_adapter.h"

namespace g2p::experiments {

learners::Frame ToFrame(const tasks::Observation& obs, const std::string& instruction) {
  learners::Frame f;
  f.instruction = instruction;
  if (!obs.agentview_rgb.empty()) {
    f.image_size = tasks::kImageSize;
    f.policy_rgb = obs.agentview_rgb;
    f.wrist_rgb = obs.eye_in_hand_rgb;
  }
  f.ee_pos = obs.ee_pos;
  f.ee_ori = obs.ee_ori;
  f.gripper = obs.gripper_states;
  std::copy(obs.joint_states.data(), obs.joint_states.data() + learners::kJoints, f.joints.begin());
  f.privileged_state = obs.privileged_state;
  return f;
}

}  // namespace g2p::experiments
