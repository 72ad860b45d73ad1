// Where the hand first closes: the description against angles set by hand, the summary against
// lines drawn by hand, the stored-demo reading against the arrays it reads, and the JSON form's
// round trip and refusals.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "core/data/analysis/first_close.h"
#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// A hand pointing down (a half turn about x) and turned by `yaw` about the vertical, as axis-angle.
std::array<double, 3> HandDown(double yaw_deg) {
  const Eigen::AngleAxisd aa(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d w = aa.angle() * aa.axis();
  return {w.x(), w.y(), w.z()};
}

Pose7 ObjectAt(double x, double y, double yaw_deg) {
  return {x, y, 0.82, std::cos(yaw_deg * kDeg / 2), 0, 0, std::sin(yaw_deg * kDeg / 2)};
}

TEST(FirstClose, DescribeReadsTheTurnsAndTheOffset) {
  CloseEvent e;
  e.step = 12;
  e.hand_ori_start = HandDown(10);
  e.hand_ori = HandDown(35);
  e.object_start = ObjectAt(0.1, -0.2, 40);
  e.object = ObjectAt(0.102, -0.199, 41);
  e.hand = {0.105, -0.2, 0.85};
  const CloseRow r = Describe(e);
  EXPECT_EQ(r.step, 12);
  EXPECT_NEAR(r.offset_mm[0], 3.0, 1e-9);
  EXPECT_NEAR(r.offset_mm[1], -1.0, 1e-9);
  EXPECT_NEAR(r.offset_mm[2], 30.0, 1e-9);
  // The hand's closing axis is its y, flipped by the half turn about x: a yaw of ψ points it at
  // ψ + 180°, which a parallel gripper cannot tell from ψ. So against an object at φ: ψ − φ, folded.
  EXPECT_NEAR(r.yaw_to_object, 35 - 41, 1e-9);
  EXPECT_NEAR(r.turned, 25, 1e-9);
  EXPECT_NEAR(r.asked, 40 - 10, 1e-9);
  // Folding: 100° apart is −80° for a gripper that is the same under a half turn.
  e.object_start = ObjectAt(0.1, -0.2, 110);
  EXPECT_NEAR(Describe(e).asked, -80, 1e-9);
}

std::vector<std::optional<CloseEvent>> Events(int n, double slope, double noise_m, uint64_t seed) {
  Rng rng(seed);
  std::vector<std::optional<CloseEvent>> out;
  for (int i = 0; i < n; ++i) {
    CloseEvent e;
    e.object_start = ObjectAt(0.5 + 0.03 * rng.Normal(), 0.02 * rng.Normal(), 0);
    for (int k = 0; k < 2; ++k) e.hand[k] = 0.3 + slope * e.object_start[k] + noise_m * rng.Normal();
    e.hand_ori_start = e.hand_ori = HandDown(0);
    out.push_back(e);
  }
  return out;
}

TEST(FirstClose, SummaryTellsAReaderFromAReplayer) {
  auto reader = Events(30, 1.0, 0.0005, 1);
  reader.push_back(std::nullopt);  // one rollout never closed
  const CloseSummary r = Summarise(reader);
  EXPECT_EQ(r.rollouts, 31);
  EXPECT_EQ(r.closed, 30);
  for (const Follow& f : r.position) {
    EXPECT_NEAR(*f.slope, 1.0, 0.05);
    EXPECT_GT(*f.r, 0.98);
    EXPECT_LE(f.r_interval.lo, *f.r);
    EXPECT_GE(f.r_interval.hi, *f.r);
    EXPECT_NEAR(f.residual, 0.5, 0.25);  // mm: the 0.5 mm of noise drawn
  }
  EXPECT_FALSE(r.turn.slope.has_value());  // no object turned: nothing to follow
  EXPECT_EQ(FollowText(r.turn), "–");
  const CloseSummary replay = Summarise(Events(30, 0.0, 0.0, 2));
  EXPECT_NEAR(*replay.position[0].slope, 0.0, 1e-12);
  EXPECT_FALSE(replay.position[0].r.has_value());
  EXPECT_EQ(FollowText(replay.position[0]), "+0.00 (r –)");
  EXPECT_GT(replay.position[0].residual, 15.0);  // the object's 3 cm spread, all missed
  EXPECT_EQ(Summarise(Events(2, 1.0, 0.001, 3)).position[0].slope, std::nullopt);  // under 3 closes
}

// A demo of 6 steps: joints 7, the width, two objects; the gripper closes from step 3 on.
Demo SmallDemo() {
  Demo d;
  d.steps = 6;
  d.joints = 7;
  d.state_dim = 8 + 14;
  for (int t = 0; t < 6; ++t) {
    const double a[7] = {0, 0, 0, 0, 0, 0, t < 3 ? -1.0 : 1.0};
    d.actions.insert(d.actions.end(), a, a + 7);
    d.rewards.push_back(t == 5);
    for (int k = 0; k < 8; ++k) d.states.push_back(0.0);
    for (int o = 0; o < 2; ++o) {
      const Pose7 p = ObjectAt(0.4 + 0.2 * o + 0.001 * t, -0.1 * o, 5.0 * t);
      d.states.insert(d.states.end(), p.begin(), p.end());
    }
    const std::array<double, 3> w = HandDown(2.0 * t);
    const double pos[3] = {0.6 + 0.0001 * t, -0.1, 0.9 - 0.01 * t};
    d.ee_pos.insert(d.ee_pos.end(), pos, pos + 3);
    d.ee_ori.insert(d.ee_ori.end(), w.begin(), w.end());
  }
  return d;
}

TEST(FirstClose, ReadsAStoredDemosArrays) {
  const Demo d = SmallDemo();
  const std::optional<CloseEvent> e = FirstClose(d, 1, "demo_0");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->step, 3);
  EXPECT_EQ(e->object_index, 1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(e->hand[k], d.ee_pos[9 + k]);
    EXPECT_EQ(e->hand_ori[k], d.ee_ori[9 + k]);
    EXPECT_EQ(e->hand_ori_start[k], d.ee_ori[k]);
  }
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(e->object_start[k], d.states[8 + 7 + k]);
    EXPECT_EQ(e->object[k], d.states[3 * d.state_dim + 8 + 7 + k]);
  }
  EXPECT_EQ(NearestObjectAtClose({d, d}, "f.h5"), 1);  // the hand at x 0.6 is over the second object
  Demo open = d;
  for (int t = 0; t < 6; ++t) open.actions[t * 7 + 6] = -1;
  EXPECT_FALSE(FirstClose(open, 0, "demo_1").has_value());
  try {
    FirstClose(d, 2, "f.h5 demo_0");
    FAIL() << "an object the states do not hold was read";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("f.h5 demo_0: states of width 22 hold no object 2"), std::string::npos)
        << err.what();
  }
}

TEST(FirstClose, JsonRoundTripsAndRefusesWhatItDidNotWrite) {
  const std::optional<CloseEvent> e = FirstClose(SmallDemo(), 0, "demo");
  const CloseEvent back = CloseEventFromJson(nlohmann::json::parse(ToJson(*e).dump()), "r.json");
  EXPECT_EQ(back.step, e->step);
  EXPECT_EQ(back.object_index, e->object_index);
  EXPECT_EQ(back.hand, e->hand);
  EXPECT_EQ(back.hand_ori, e->hand_ori);
  EXPECT_EQ(back.hand_ori_start, e->hand_ori_start);
  EXPECT_EQ(back.object, e->object);
  EXPECT_EQ(back.object_start, e->object_start);
  const auto refused = [&](nlohmann::json j, const std::string& expected) {
    try {
      CloseEventFromJson(j, "r.json");
      ADD_FAILURE() << "accepted " << j.dump();
    } catch (const Error& err) {
      EXPECT_NE(std::string(err.what()).find(expected), std::string::npos) << err.what();
    }
  };
  nlohmann::json j = ToJson(*e);
  refused(nlohmann::json::array(), "r.json: a close event is [], expected an object");
  j.erase("hand");
  refused(j, "r.json: close event field 'hand' is missing, expected 3 numbers");
  j = ToJson(*e);
  j["object"] = {1, 2, 3};
  refused(j, "close event field 'object' is [1,2,3], expected 7 numbers");
  j = ToJson(*e);
  j["hand_ori"][1] = "x";
  refused(j, "close event field 'hand_ori' holds \"x\", expected a number");
  j = ToJson(*e);
  j["step"] = -1;
  refused(j, "close event field 'step' is -1, expected a step index ≥ 0");
  j = ToJson(*e);
  j.erase("object_index");
  refused(j, "close event field 'object_index' is missing");
}

}  // namespace
}  // namespace g2p::analysis
