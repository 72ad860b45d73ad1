// A small, valid g2p.recording/1 for tests: T frames at 30 Hz, two objects (a bowl with a fill
// level and a box), both hands tracked with unit quaternions, a grasp/release pair, progress of
// all three predicate kinds, and simulator truth.
#pragma once

#include <cmath>

#include "core/data/io/recording.h"

namespace g2p::testing {

inline Recording SmallRecording(int64_t t = 12) {
  Recording r;
  r.player = "p00";
  r.recipe = "tomato_soup";
  r.scene = "kitchen_a";
  r.seed = 7;
  r.width = 224;
  r.height = 224;
  r.K = {200, 0, 112, 0, 200, 112, 0, 0, 1};
  r.object_names = {"bowl_0", "box_1"};
  r.capacity_ml = {500.0f, 0.0f};
  for (int64_t f = 0; f < t; ++f) {
    r.time.push_back(f / 30.0);
    for (int i = 0; i < 16; ++i) r.T_wc.push_back(i % 5 == 0 ? 1.0 : 0.0);
    r.T_wc[f * 16 + 11] = 0.5;  // camera 0.5 m behind the origin
    for (HandStream* h : {&r.left, &r.right}) {
      for (int j = 0; j < kHandJoints; ++j) {
        const float p[7] = {0.01f * j, 0.1f * f, 0.5f, 1, 0, 0, 0};
        h->joints.insert(h->joints.end(), p, p + 7);
      }
      h->tracked.push_back(1);
      const double palm[7] = {0, 0.1 * f, 0.5, 1, 0, 0, 0};
      h->true_palm.insert(h->true_palm.end(), palm, palm + 7);
    }
    for (int o = 0; o < 2; ++o) {
      const float pose[7] = {0.3f * o, 0.0f, 0.9f, std::cos(0.1f * f), 0, 0, std::sin(0.1f * f)};
      r.object_poses.insert(r.object_poses.end(), pose, pose + 7);
    }
    r.fill.push_back(0.5f * f / t);
    r.fill.push_back(NAN);
    r.subtask.push_back(static_cast<int16_t>(f < t / 2 ? 0 : 1));
  }
  r.events = {{2, 1, 0, 0}, {8, 1, 0, 1}};
  r.done = {{0, static_cast<uint32_t>(t / 2), 0, 1},
            {1, static_cast<uint32_t>(t - 2), 1, 1},
            {1, static_cast<uint32_t>(t - 1), 2, 0}};
  r.true_contacts = {{1, 0, 2, 8, {0.01, 0.02, 0.93}}};
  r.game = {{0, GameEvent::kPrompt, "Put the tomato in the pot.", "把番茄放进锅里。"},
            {static_cast<uint32_t>(t - 1), GameEvent::kFeedback, "Well done!", "做得好！"}};
  return r;
}

}  // namespace g2p::testing
