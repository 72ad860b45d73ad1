// A small, valid affordance-labels file's contents for tests: two recordings with their
// identities, one grasp, two labelled frames.
#pragma once

#include "core/data/gameplay/affordance_labels.h"

namespace g2p::testing {

inline Labels SmallLabels() {
  Labels l;
  l.image_width = l.image_height = 128;
  l.recordings = {"a.h5", "b.h5"};
  l.sources = {{"0123456789abcdef", 300, 5}, {"fedcba9876543210", 200, 6}};
  GraspLabel g;
  g.recording = 1;
  g.t_c = 50, g.t_r = 80, g.t_r_kp = 70;
  g.object = 3;
  g.palm_c = {0.1, 0.2, 0.3, 1, 0, 0, 0};
  g.palm_kp = {0.2, 0.2, 0.4, 1, 0, 0, 0};
  g.subgoal = {0.1f, 0, 0.1f, 1, 0, 0, 0, 1, 0};
  l.grasps = {g};
  l.frames = {{1, 40, 0, 60.5f, 70.25f, 1}, {1, 60, 0, 61.0f, 71.0f, 1}};
  return l;
}

}  // namespace g2p::testing
