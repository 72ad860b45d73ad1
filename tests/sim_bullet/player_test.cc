// The simulated players can actually cook: every primitive succeeds in most seeded attempts,
// and their grasps look like grasps to a kinematics-only detector (issue 4's input).
#include <gtest/gtest.h>

#include <cmath>

#include "core/gameplay/finger_curl.h"
#include "sim_bullet/kitchen/session.h"

namespace g2p::kitchen {
namespace {

struct Tally {
  int ok[3] = {0, 0, 0}, all[3] = {0, 0, 0};
};

Tally Play(const std::string& recipe, int seeds, double minutes) {
  Tally t;
  for (int seed = 0; seed < seeds; ++seed) {
    SessionConfig c;
    c.seed = 40 + seed;
    c.player = seed;
    c.minutes = minutes;
    c.recipe = recipe;
    for (const auto& d : PlaySession(c).done) {
      ++t.all[d.predicate];
      t.ok[d.predicate] += d.success;
    }
  }
  return t;
}

TEST(Players, PickAndPlaceSucceeds) {
  const Tally t = Play("kitchen_cleanup", 3, 1.0);
  ASSERT_GE(t.all[0], 8);
  EXPECT_GE(t.ok[0], 0.85 * t.all[0]) << t.ok[0] << "/" << t.all[0];
}

TEST(Players, PouringReachesItsVolume) {
  const Tally t = Play("green_tea", 3, 1.0);
  ASSERT_GE(t.all[2], 3);
  EXPECT_GE(t.ok[2], 0.66 * t.all[2]) << t.ok[2] << "/" << t.all[2];
}

TEST(Players, LadlingServesTheBowl) {
  // tomato_soup: a pour into the pot, then the ladle (tool use) from the pot into the bowl.
  const Tally t = Play("tomato_soup", 3, 2.0);
  ASSERT_GE(t.all[2], 6);
  EXPECT_GE(t.ok[2], 0.66 * t.all[2]) << t.ok[2] << "/" << t.all[2];
}

TEST(Players, GraspsCloseTheFingersAfterAReach) {
  SessionConfig c;
  c.seed = 9;
  c.minutes = 1.0;
  const Recording r = PlaySession(c);
  int checked = 0;
  for (const GraspEvent& e : r.events) {
    if (e.kind != 0 || e.frame < 30) continue;
    const HandStream& h = r.hand(e.hand);
    const float* now = &h.joints[e.frame * 26 * 7];
    const float* before = &h.joints[(e.frame - 30) * 26 * 7];
    EXPECT_GT(FingerCurl(now), FingerCurl(before) + 0.3) << "frame " << e.frame;
    // The palm came from ≥ 6 cm away in the second before contact (the extraction's rule).
    const double* p1 = &h.true_palm[e.frame * 7];
    const double* p0 = &h.true_palm[(e.frame - 30) * 7];
    EXPECT_GT(std::hypot(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]), 0.06) << "frame " << e.frame;
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

}  // namespace
}  // namespace g2p::kitchen
