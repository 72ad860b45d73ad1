// Grasp-interval rules on hand-built recordings whose right answer is known: percentiles,
// hysteresis, the 5-frame, 3-second and 6-cm rules, and dropouts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/data/gameplay/finger_curl.h"
#include "core/data/gameplay/grasp_intervals.h"
#include "tests/testing/recordings.h"

namespace g2p {
namespace {

// Writes frame t of a hand with finger curl exactly `curl` (each finger a planar chain bent by
// curl·π/6 at each of its three joints) and the palm at `palm`.
void SetHand(HandStream& h, int64_t t, double curl, const std::array<double, 3>& palm) {
  float* j = &h.joints[t * kHandJoints * 7];
  auto put = [&](int k, double x, double y, double z) {
    const float v[7] = {float(x), float(y), float(z), 1, 0, 0, 0};
    std::copy(v, v + 7, j + 7 * k);
  };
  put(0, palm[0], palm[1], palm[2]);
  put(1, palm[0], palm[1], palm[2] + 0.05);
  for (int k = 2; k < 6; ++k) put(k, palm[0] + 0.03, palm[1], palm[2] - 0.01 * k);
  const double bend = curl * std::numbers::pi / 6.0;
  for (int f = 0; f < 4; ++f) {
    double x = palm[0] - 0.02 * f, y = palm[1], z = palm[2];
    for (int b = 0; b < 5; ++b) {
      put(6 + 5 * f + b, x, y, z);
      const double a = b * bend;  // bone b leaves joint b at angle b·bend
      y -= 0.03 * std::sin(a);
      z -= 0.03 * std::cos(a);
    }
  }
}

// 600 frames of a right hand at rest (curl 0.1) with closures [start, end) at `curl`, the palm
// moving `approach` metres in the second before each closure.
Recording Scripted(const std::vector<std::pair<int, int>>& closures, double approach = 0.2, double curl = 1.0) {
  Recording r = testing::SmallRecording(600);
  for (int64_t t = 0; t < 600; ++t) {
    double c = 0.1, x = 0.0;
    for (const auto& [a, b] : closures) {
      if (t >= a && t < b) c = curl;
      if (t >= a - 30 && t < a) x = approach * (t - (a - 30)) / 30.0;  // reaching in
      if (t >= a && t < b) x = approach;
    }
    SetHand(r.right, t, c + 0.001 * std::sin(0.37 * t), {x, 0.0, 1.0});  // a little noise so percentiles are strict
    SetHand(r.left, t, 0.1, {0, 0.5, 1.0});
  }
  r.events.clear();  // the curl rules alone: without game events the game-grasp rule is skipped
  return r;
}

TEST(GraspIntervals, CurlHelperIsExact) {
  HandStream h;
  h.joints.resize(kHandJoints * 7);
  SetHand(h, 0, 0.7, {0, 0, 0});
  EXPECT_NEAR(FingerCurl(h.joints.data()), 0.7, 1e-5);
}

TEST(GraspIntervals, PercentileMatchesNumpysLinearRule) {
  // numpy.percentile([1, 2, 3, 4, 10], [35, 55]) = [2.4, 3.2]
  EXPECT_NEAR(Percentile({10, 1, 4, 2, 3}, 35), 2.4, 1e-12);
  EXPECT_NEAR(Percentile({10, 1, 4, 2, 3}, 55), 3.2, 1e-12);
  EXPECT_EQ(Percentile({5}, 90), 5);
}

TEST(GraspIntervals, FindsAClosureWithItsOnsetAtThePalmSpeedMinimum) {
  // Closed half the time: the paper's percentile thresholds fall between open and closed.
  const Recording r = Scripted({{100, 400}}, 0.2);
  GraspRuleCounts n;
  GraspConfig c;
  c.thresholds = GraspConfig::Thresholds::kPercentile;
  const auto g = DetectGraspIntervals(r, c, &n);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].hand, 1);
  EXPECT_NEAR(static_cast<double>(g[0].t_c), 100, 2);  // the palm stops as the fingers close
  EXPECT_TRUE(g[0].truncated);                         // 300 frames > 3 s at 30 Hz
  EXPECT_EQ(g[0].t_r, g[0].t_c + 89);
  EXPECT_GT(n.high_threshold[1], 0.5);
}

TEST(GraspIntervals, ContactIsTheStopNearestTheClosureNotTheSlowestLater) {
  // The palm stops on the object at frame 100 with a little tremor, lifts 8 cm over frames
  // 103–111 and then rests perfectly still: the slowest frame in the search window is the
  // second stop, but the contact is the first.
  Recording r = Scripted({{100, 400}});
  for (int64_t t = 100; t < 400; ++t) {
    const double lift = std::clamp((t - 103) / 8.0, 0.0, 1.0) * 0.08;
    const double tremor = t < 103 ? 0.001 * (t % 2) : 0.0;
    SetHand(r.right, t, 1.0 + 0.001 * std::sin(0.37 * t), {0.2 + tremor, 0.0, 1.0 + lift});
  }
  const auto g = DetectGraspIntervals(r, GraspConfig{});
  ASSERT_EQ(g.size(), 1u);
  EXPECT_NEAR(static_cast<double>(g[0].t_c), 100, 2);
}

TEST(GraspIntervals, FourFramesAreJitterFiveAreAGrasp) {
  const GraspConfig c;  // bimodal thresholds: the closures are brief, percentiles would sit at rest
  // The palm stops one frame into each scripted closure (central differences), so t_c is the
  // closure's second frame: a closure of n frames is an interval of n − 1.
  EXPECT_EQ(DetectGraspIntervals(Scripted({{100, 105}, {300, 500}}), c).size(), 1u);  // 4 frames: jitter
  const auto g = DetectGraspIntervals(Scripted({{100, 106}, {300, 500}}), c);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].t_r - g[0].t_c + 1, 5u);  // exactly the minimum: kept
}

TEST(GraspIntervals, TooLittlePreContactMotionIsRejected) {
  const GraspConfig c;
  GraspRuleCounts n;
  EXPECT_TRUE(DetectGraspIntervals(Scripted({{100, 200}}, 0.05), c, &n).empty());
  EXPECT_EQ(n.low_motion, 1);
  EXPECT_EQ(DetectGraspIntervals(Scripted({{100, 200}}, 0.07), c).size(), 1u);
}

// A closure the game logged no grasp for (an idle hand curling) is dropped; one it did is kept,
// with the event up to the slack before the onset; the rule can be turned off.
TEST(GraspIntervals, AClosureTheGameSawGraspNothingIsDropped) {
  Recording r = Scripted({{100, 200}, {300, 400}});
  r.events = {{90, 1, 2, 0}, {190, 1, 2, 1}, {290, 0, 3, 0}};  // a right-hand grasp before 100 only
  const GraspConfig c;
  GraspRuleCounts n;
  const auto kept = DetectGraspIntervals(r, c, &n);
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_LT(kept[0].t_c, 200u);
  EXPECT_EQ(n.no_game_grasp, 1);  // the second: only the left hand grasped then
  r.events[0].frame = 100 - 16;   // 16 frames = 0.53 s before the onset: beyond the 0.5 s slack
  EXPECT_EQ(DetectGraspIntervals(r, c).size(), 0u);
  GraspConfig off;
  off.require_game_grasp = false;
  EXPECT_EQ(DetectGraspIntervals(r, off).size(), 2u);
}

TEST(GraspIntervals, HysteresisKeepsOneIntervalThroughChatter) {
  // Inside the closure the curl dips between the thresholds every other frame: still one grasp.
  Recording r = Scripted({{100, 200}});
  const GraspConfig c;
  GraspRuleCounts n;
  DetectGraspIntervals(r, c, &n);
  const double mid = 0.5 * (n.low_threshold[1] + n.high_threshold[1]);
  for (int t = 120; t < 180; t += 2) SetHand(r.right, t, mid, {0.2, 0.0, 1.0});
  EXPECT_EQ(DetectGraspIntervals(r, c).size(), 1u);
}

TEST(GraspIntervals, ADropoutEndsTheIntervalWithoutBridging) {
  Recording r = Scripted({{100, 200}});
  for (int t = 150; t < 160; ++t) r.right.tracked[t] = 0;
  const GraspConfig c;
  const auto g = DetectGraspIntervals(r, c);
  ASSERT_GE(g.size(), 1u);
  EXPECT_EQ(g[0].t_r, 149u);  // ends at the last tracked frame
  EXPECT_TRUE(g[0].cut_by_dropout);
  for (const auto& i : g) EXPECT_FALSE(i.t_c < 160 && i.t_r >= 150) << "an interval bridges the dropout";
}

TEST(GraspIntervals, AHandReappearingClosedIsNotANewGrasp) {
  // Lost mid-hold and found again still closed: the onset was never seen, so no second grasp.
  Recording r = Scripted({{100, 300}});
  for (int t = 150; t < 160; ++t) r.right.tracked[t] = 0;
  const GraspConfig c;
  GraspRuleCounts n;
  EXPECT_EQ(DetectGraspIntervals(r, c, &n).size(), 1u);
  EXPECT_EQ(n.resumed_closed, 1);
}

}  // namespace
}  // namespace g2p
