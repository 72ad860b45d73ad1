// Extraction on real play with tracking taken away: a recording with long dropouts yields fewer
// labels, not wrong ones. The same session is extracted twice, once as recorded and once
// with the right hand untracked for 40 s (its reported pose frozen, as a headset does).
#include <gtest/gtest.h>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/gameplay/grasp_intervals.h"
#include "core/data/gameplay/label_quality.h"
#include "sim_bullet/kitchen/session.h"

namespace g2p {
namespace {

TEST(ExtractionOnPlay, LongDropoutsGiveFewerLabelsNotWrongOnes) {
  kitchen::SessionConfig c;
  c.seed = 12;
  c.player = 1;
  c.minutes = 2.0;
  const Recording full = kitchen::PlaySession(c);
  Recording cut = full;
  const int64_t from = 600, to = 1800;  // 20 s to 60 s
  for (int64_t t = from; t < to; ++t) {
    cut.right.tracked[t] = 0;
    std::copy_n(&cut.right.joints[(from - 1) * kHandJoints * 7], kHandJoints * 7,
                &cut.right.joints[t * kHandJoints * 7]);
  }
  const GraspConfig config;
  const auto a = DetectGraspIntervals(full, config), b = DetectGraspIntervals(cut, config);
  int right_a = 0, right_b = 0;
  for (const auto& g : a) right_a += g.hand == 1;
  for (const auto& g : b) right_b += g.hand == 1;
  EXPECT_LT(right_b, right_a);  // fewer
  // Not wrong: every right-hand interval of the cut recording avoids the dropout, and the
  // intervals away from it are the ones the full recording has.
  for (const auto& g : b) {
    if (g.hand != 1) continue;
    EXPECT_TRUE(g.t_r < from || g.t_c >= to) << g.t_c << "–" << g.t_r;
    bool same = false;
    for (const auto& h : a) same |= h.hand == 1 && h.t_c == g.t_c;
    if (g.t_c >= to + 90 || g.t_r + 90 < from) {
      EXPECT_TRUE(same) << "interval at " << g.t_c << " is new";
    }
  }
  Labels la, lb;
  la.recordings = lb.recordings = {"r"};
  AppendLabels(full, 0, a, la);
  AppendLabels(cut, 0, b, lb);
  for (const FrameLabel& f : lb.frames)
    if (lb.grasps[f.grasp].hand == 1) {
      EXPECT_TRUE(f.frame < from || f.frame >= to) << f.frame;
    }
  const ContactScores sa = ScoreContacts(full, 0, la), sb = ScoreContacts(cut, 0, lb);
  EXPECT_LT(sb.labels, sa.labels);
  EXPECT_GE(sb.pck(), 0.95);  // what remains is as good as before
  const IntervalScores ib = ScoreIntervals(cut, b);
  EXPECT_GE(ib.precision(), 0.95);
}

}  // namespace
}  // namespace g2p
