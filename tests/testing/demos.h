// A small, valid robomimic-layout demos file for tests: `demos` demos of T steps, a straight
// end-effector path that descends onto a grasp at step T/2, images of `image` pixels, the mask
// centroids of two objects.
#pragma once

#include <cmath>

#include "core/data/io/demos.h"

namespace g2p::testing {

inline DemosFile SmallDemos(int demos = 2, int64_t t = 20, int64_t image = 8) {
  DemosFile f;
  f.env_args = R"({"task": "bowl_on_plate", "seed": 3, "controller": "OSC_POSE"})";
  for (int d = 0; d < demos; ++d) {
    Demo x;
    x.steps = t;
    x.state_dim = 5;
    x.image_size = image;
    for (int64_t s = 0; s < t; ++s) {
      const double a[7] = {0.1 * d, -0.5, std::sin(0.3 * s), 0, 0, 0.2, s < t / 2 ? -1.0 : 1.0};
      x.actions.insert(x.actions.end(), a, a + 7);
      x.rewards.push_back(s + 1 == t ? 1.0 : 0.0);
      x.dones.push_back(s + 1 == t ? 1 : 0);
      for (int k = 0; k < 5; ++k) x.states.push_back(0.01 * (s + k + d));
      const double z = 0.3 - 0.02 * std::min<int64_t>(s, t / 2);  // descends 2 cm a step onto the grasp
      const double p[3] = {0.1 * d, 0.0, z}, o[3] = {3.14, 0, 0}, g[2] = {0.04, -0.04};
      x.ee_pos.insert(x.ee_pos.end(), p, p + 3);
      x.ee_ori.insert(x.ee_ori.end(), o, o + 3);
      x.gripper_states.insert(x.gripper_states.end(), g, g + 2);
      for (int j = 0; j < 7; ++j) x.joint_states.push_back(0.1 * j + 0.001 * s);
    }
    x.agentview_rgb.resize(t * image * image * 3);
    x.eye_in_hand_rgb.resize(t * image * image * 3);
    for (size_t i = 0; i < x.agentview_rgb.size(); ++i) {
      x.agentview_rgb[i] = static_cast<uint8_t>(i * 7 + d);
      x.eye_in_hand_rgb[i] = static_cast<uint8_t>(i * 3 + 1);
    }
    DemoGrasp g;
    g.frame = static_cast<uint32_t>(t / 2);
    g.contact = {0.1 * d, 0.0, 0.3 - 0.02 * (t / 2)};
    g.uv = {4.5f, 3.25f};
    g.valid = 1;
    x.grasps = {g};
    // Two objects' mask centroids: the first drifts across the image, the second is out of view.
    x.centroid_objects = 2;
    for (int64_t s = 0; s < t; ++s)
      for (float v : {0.2f + 0.02f * s, 0.5f, 30.0f + s, 0.0f, 0.0f, 0.0f}) x.object_centroids.push_back(v);
    f.demos.push_back(std::move(x));
  }
  return f;
}

}  // namespace g2p::testing
