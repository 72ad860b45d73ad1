// The simulated players can actually cook: every primitive succeeds in most seeded attempts,
// and their grasps look like grasps to a kinematics-only detector (the extractor's input).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "core/data/gameplay/finger_curl.h"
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

TEST(Players, GraspWithinArmsReachAndInViewOfTheHeadset) {
  // People walk up to what they pick up and bend for low things: at every true contact the
  // palm is within a metre of the eyes, and the headset tracks the hand (it loses hands beyond
  // 1.05 m, so players who grasped from afar made grasps no camera could see).
  int contacts = 0, tracked = 0;
  for (int player = 0; player < 3; ++player) {
    SessionConfig c;
    c.seed = 21;
    c.player = player;
    c.minutes = 1.5;
    const Recording r = PlaySession(c);
    for (const TrueContact& t : r.true_contacts) {
      Eigen::Matrix4d T;
      for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = r.T_wc[t.t_contact * 16 + i];
      const Eigen::Vector3d eye = -T.topLeftCorner<3, 3>().transpose() * T.topRightCorner<3, 1>();
      const double* p = &r.hand(t.hand).true_palm[t.t_contact * 7];
      EXPECT_LT((Eigen::Vector3d(p[0], p[1], p[2]) - eye).norm(), 1.0) << r.player << " frame " << t.t_contact;
      ++contacts;
      tracked += r.hand(t.hand).tracked[t.t_contact];
    }
  }
  ASSERT_GE(contacts, 15);
  EXPECT_GE(tracked, 0.9 * contacts) << tracked << "/" << contacts;
}

// The release a hand's events give a contact at frame t_contact: its next release, the frame
// before its next grasp, or the session's last frame.
uint32_t ReleaseFromEvents(const Recording& r, const TrueContact& t) {
  for (const GraspEvent& e : r.events)
    if (e.hand == t.hand && e.frame > t.t_contact) return e.kind == 1 ? e.frame : std::max(t.t_contact, e.frame - 1);
  return static_cast<uint32_t>(r.frames() - 1);
}

// A true contact lasts from the game's grasp event to the hand's next release, and a hold the
// session ends lasts to its last frame; read from the events stream, not from the recorder's
// bookkeeping. The session's end is cut into a hold on purpose (a shorter session is a prefix of
// a longer one), so the case does not depend on where a build's physics happens to end one.
TEST(Players, TrueContactsLastUntilTheReleaseOrTheSessionsEnd) {
  SessionConfig c;
  c.seed = 7;
  c.minutes = 1.5;
  const Recording full = PlaySession(c);
  ASSERT_FALSE(full.true_contacts.empty());
  const TrueContact* held = nullptr;
  for (const TrueContact& t : full.true_contacts) {
    EXPECT_EQ(t.t_release, ReleaseFromEvents(full, t)) << "hand " << int(t.hand) << " contact at " << t.t_contact;
    if (!held && t.t_release >= t.t_contact + 4 && t.t_release + 1 < static_cast<uint32_t>(full.frames())) held = &t;
  }
  ASSERT_NE(held, nullptr) << "no hold of four frames to cut the session in";
  const uint32_t cut = (held->t_contact + held->t_release) / 2;
  c.minutes = (cut + 1) / (60.0 * full.fps);
  const Recording cut_short = PlaySession(c);
  ASSERT_EQ(cut_short.frames(), int64_t{cut} + 1);
  int open_at_end = 0;
  for (const TrueContact& t : cut_short.true_contacts) {
    EXPECT_EQ(t.t_release, ReleaseFromEvents(cut_short, t)) << "hand " << int(t.hand) << " contact at " << t.t_contact;
    if (t.hand == held->hand && t.t_contact == held->t_contact) open_at_end += t.t_release == cut;
  }
  EXPECT_EQ(open_at_end, 1) << "the hold from frame " << held->t_contact << " ends with the session at " << cut;
}

}  // namespace
}  // namespace g2p::kitchen
