// The affordance evaluation: top-1 and top-K PCK, the strength calibration and the sub-goal
// means against counts made by hand, the per-row scores against an independent arg-max and the
// readout's own peaks, and the bootstrap over episodes on samples whose interval is known.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "learners/affordance/evaluate.h"
#include "learners/affordance/feature_cache.h"

namespace g2p::affordance {
namespace {

RowScore Contact(int64_t episode, double top1, double topk, int rank) {
  RowScore s;
  s.episode = episode, s.contact = true, s.top1 = top1, s.topk = topk, s.centre = 20, s.nearest_rank = rank;
  return s;
}

TEST(AffordanceEval, SummaryCountsAsByHand) {
  std::vector<RowScore> rows = {Contact(0, 1.5, 1.5, 0), Contact(0, 12, 3, 1), Contact(1, 30, 7.5, 2),
                                Contact(1, 30, 9, 0)};
  RowScore sub;  // a sub-goal row without a contact
  sub.subgoal = true, sub.position_m = 0.2, sub.rotation_deg = 10;
  rows.push_back(sub);
  sub.position_m = 0.1, sub.rotation_deg = 20;
  rows.push_back(sub);
  const AffordanceMetrics m = Summarise(rows, 3);
  EXPECT_EQ(m.contacts, 4);
  EXPECT_EQ(m.subgoals, 2);
  EXPECT_DOUBLE_EQ(m.pck2, 0.25);       // 1.5
  EXPECT_DOUBLE_EQ(m.pck8, 0.25);       // 12 and 30 are beyond 8
  EXPECT_DOUBLE_EQ(m.topk_pck4, 0.5);   // 1.5, 3
  EXPECT_DOUBLE_EQ(m.topk_pck8, 0.75);  // 1.5, 3, 7.5
  // Of the three rows with a peak within 8 cells, the nearest is the strongest in one.
  EXPECT_DOUBLE_EQ(m.strongest_is_nearest, 1.0 / 3);
  EXPECT_DOUBLE_EQ(m.centre_pck8, 0.0);
  EXPECT_NEAR(m.position_error_m, 0.15, 1e-12);
  EXPECT_NEAR(m.rotation_error_deg, 15, 1e-12);
}

TEST(AffordanceEval, TheNearestCentroidIsTheNearestObjectInView) {
  // Three objects: at (0.25, 0.25) in view, at (0.5, 0.5) hidden (0 pixels), at (0.75, 0.5) in view.
  const float c[9] = {0.25f, 0.25f, 40, 0, 0, 0, 0.75f, 0.5f, 12};
  // A contact at (0.5, 0.5): the hidden object would be at 0; the nearest in view is the third,
  // 0.25 of the image = 16 cells away (the first: hypot(16, 16) = 22.6).
  EXPECT_DOUBLE_EQ(NearestCentroidDistance(c, 3, 0.5, 0.5), 16.0);
  EXPECT_NEAR(NearestCentroidDistance(c, 3, 0.2, 0.3), 64 * std::sqrt(0.05 * 0.05 + 0.05 * 0.05), 1e-5);
  const float none[3] = {0, 0, 0};
  EXPECT_TRUE(std::isinf(NearestCentroidDistance(none, 1, 0.5, 0.5)));
  // Summarised over the rows that have centroids; a row with none in view is a miss.
  std::vector<RowScore> rows = {Contact(0, 1, 1, 0), Contact(0, 1, 1, 0), Contact(1, 1, 1, 0), Contact(1, 1, 1, 0)};
  rows[0].object = 1.5, rows[1].object = 6, rows[2].object = std::numeric_limits<double>::infinity();
  const AffordanceMetrics m = Summarise(rows, 3);
  EXPECT_EQ(m.object_rows, 3);
  EXPECT_DOUBLE_EQ(m.object_pck2, 1.0 / 3);
  EXPECT_DOUBLE_EQ(m.object_pck8, 2.0 / 3);
  const AffordanceMetrics b = NearestObjectBaseline(m);
  EXPECT_EQ(b.contacts, 3);
  EXPECT_DOUBLE_EQ(b.pck8, 2.0 / 3);
  EXPECT_EQ(b.subgoals, 0);
}

TEST(AffordanceEval, RowScoresAgreeWithTheArgMaxAndTheReadout) {
  const int64_t n = 40, c = 8;
  Rng rng(5);
  Tensor features = Tensor::Empty({n, c, 16, 16}), targets = Tensor::Zeros({n, kTargetColumns});
  rng.FillNormal(features, 0.0, 1.0);
  for (int64_t i = 0; i < n; ++i) {
    float* t = targets.data() + i * kTargetColumns;
    t[kU] = static_cast<float>(rng.Uniform()), t[kV] = static_cast<float>(rng.Uniform()), t[kContactValid] = 1;
    t[kEpisode] = static_cast<float>(i % 4);
  }
  Rng init(1);
  const AffordanceHeads heads(c, init);
  std::vector<int64_t> rows(n);
  for (int64_t i = 0; i < n; ++i) rows[i] = i;
  const std::vector<RowScore> scores = ScoreRows(heads, FeatureRows(features), targets, rows, 3);
  const std::vector<RowScore> one = ScoreRows(heads, FeatureRows(features), targets, rows, 1);
  NoGradGuard no_grad;
  const HeadsOutput out = heads(Var(features));
  const Tensor peaks = TopKReadout(out.heatmap, 3, kReadoutWindow, kReadoutNms).value();
  for (int64_t i = 0; i < n; ++i) {
    const float* logits = out.heatmap.value().data() + i * 4096;
    int best = 0;
    for (int cell = 1; cell < 4096; ++cell)
      if (logits[cell] > logits[best]) best = cell;
    const float* t = targets.data() + i * kTargetColumns;
    const double gu = 64 * t[kU], gv = 64 * t[kV];
    EXPECT_NEAR(scores[i].top1, std::hypot(best % 64 + 0.5 - gu, best / 64 + 0.5 - gv), 1e-9) << i;
    double nearest = 1e9;
    for (int j = 0; j < 3; ++j)
      nearest = std::min(
          nearest, std::hypot(64 * peaks.data()[(i * 3 + j) * 3] - gu, 64 * peaks.data()[(i * 3 + j) * 3 + 1] - gv));
    EXPECT_NEAR(scores[i].topk, nearest, 1e-4) << i;
    EXPECT_GE(scores[i].nearest_rank, 0);
    EXPECT_LT(scores[i].nearest_rank, 3);
    EXPECT_LE(scores[i].topk, one[i].topk + 1e-9) << "more peaks can only come nearer";
    EXPECT_EQ(one[i].nearest_rank, 0);
    EXPECT_EQ(scores[i].episode, i % 4);
  }
}

TEST(AffordanceEval, TheMeanSubgoalBaselinePredictsTheTrainingMean) {
  // Train rows displace by (0.1, 0, 0) and (0.3, 0, 0), identity rotation; a row without a
  // sub-goal is ignored. Scored on (0.2, 0.1, 0) with a 90° turn about z: 0.1 m and 90°.
  Tensor targets = Tensor::Zeros({4, kTargetColumns});
  auto set = [&](int i, float dx, float dy, bool valid, bool turned) {
    float* t = targets.data() + i * kTargetColumns;
    t[kSubgoal] = dx, t[kSubgoal + 1] = dy, t[kSubgoalValid] = valid ? 1.0f : 0.0f;
    // ρ: R's first two columns stacked; identity = (1,0,0, 0,1,0), a 90° turn about z = (0,1,0, -1,0,0).
    const float identity[6] = {1, 0, 0, 0, 1, 0}, turn[6] = {0, 1, 0, -1, 0, 0};
    std::copy(turned ? turn : identity, (turned ? turn : identity) + 6, t + kSubgoal + 3);
  };
  set(0, 0.1f, 0, true, false);
  set(1, 0.3f, 0, true, false);
  set(2, 5.0f, 5.0f, false, true);  // not a sub-goal row: must not count
  set(3, 0.2f, 0.1f, true, true);
  const AffordanceMetrics m = MeanSubgoalBaseline(targets, {0, 1, 2}, {3});
  EXPECT_EQ(m.subgoals, 1);
  EXPECT_NEAR(m.position_error_m, 0.1, 1e-6);
  EXPECT_NEAR(m.rotation_error_deg, 90.0, 1e-3);
  EXPECT_EQ(m.contacts, 0);
}

TEST(AffordanceEval, TheBootstrapResamplesEpisodesNotRows) {
  // Two episodes of 50 rows, one all hits, one all misses: resampling two episodes gives PCK 0,
  // ½ or 1, so the 95 % interval is [0, 1]; resampling rows would have given about ½ ± 0.1.
  std::vector<RowScore> rows;
  for (int i = 0; i < 50; ++i) rows.push_back(Contact(0, 1, 1, 0));
  for (int i = 0; i < 50; ++i) rows.push_back(Contact(1, 20, 20, 0));
  const MetricsInterval ci = BootstrapOverEpisodes(rows, 3, 2000, 7);
  EXPECT_DOUBLE_EQ(ci.lo.pck8, 0.0);
  EXPECT_DOUBLE_EQ(ci.hi.pck8, 1.0);
  // Identical episodes: no spread.
  std::vector<RowScore> same;
  for (int e = 0; e < 10; ++e)
    for (int i = 0; i < 4; ++i) same.push_back(Contact(e, i < 2 ? 1 : 20, 1, 0));
  const MetricsInterval flat = BootstrapOverEpisodes(same, 3, 500, 7);
  EXPECT_DOUBLE_EQ(flat.lo.pck8, 0.5);
  EXPECT_DOUBLE_EQ(flat.hi.pck8, 0.5);
  EXPECT_DOUBLE_EQ(flat.lo.topk_pck8, 1.0);
}

}  // namespace
}  // namespace g2p::affordance
