// What a policy sees at one control step: what the robot's cameras and joints report and the
// instruction, never the simulator's state. Built the same way on both sides: from a demos file
// for training (FrameFromDemo, here) and from a rollout's observation (experiments/policy/),
// so training and evaluation cannot preprocess differently (a test holds them byte-identical).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/data/io/demos.h"

namespace g2p::learners {

inline constexpr int kJoints = 7;
// ee_pos (3) + ee_ori as the rotation's first two columns (6) + gripper (2) + joints (7).
// Not the recorded axis-angle: a fingers-down hand sits at a rotation angle near π, where the
// axis-angle vector flips sign between consecutive steps (a jump of 2π in one coordinate); the
// two columns are continuous everywhere (Zhou et al., "On the continuity of rotation
// representations", CVPR 2019).
inline constexpr int kProprioDim = 18;

struct Frame {
  int64_t image_size = 0;          // H = W (0: no images in this frame)
  std::vector<uint8_t> policy_rgb;  // H×W×3: the policy camera (agentview, or the head camera)
  std::vector<uint8_t> wrist_rgb;   // H×W×3: eye_in_hand
  std::array<double, 3> ee_pos{}, ee_ori{};
  std::array<double, 2> gripper{};
  std::array<double, kJoints> joints{};
  std::string instruction;
  // Diagnostics only (the privileged low-dimensional baseline): the simulator's state, filled
  // only for a learner that asks for it (Learner::privileged()).
  std::vector<double> privileged_state;

  bool operator==(const Frame&) const = default;
};

// The proprio vector, in the order of kProprioDim's comment.
std::array<double, kProprioDim> Proprio(const Frame& f);

// Step t of a demo as a frame (images included when the demo was read with them; the recorded
// simulator state only when `privileged`).
Frame FrameFromDemo(const Demo& demo, int64_t t, const std::string& instruction, bool privileged = false);

}  // namespace g2p::learners
