// Table V's metrics against hand values and independent computations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "core/data/analysis/diversity.h"
#include "core/data/analysis/gmm.h"
#include "core/data/analysis/tracking_quality.h"
#include "core/random/rng.h"
#include "tests/testing/demos.h"
#include "tests/testing/recordings.h"

namespace g2p::analysis {
namespace {

using Eigen::Vector3d;

std::vector<Vector3d> Cluster(Rng& rng, const Vector3d& centre, double sd, int n) {
  std::vector<Vector3d> v;
  for (int i = 0; i < n; ++i) v.push_back(centre + sd * Vector3d(rng.Normal(), rng.Normal(), rng.Normal()));
  return v;
}

TEST(Mixture, OneComponentIsTheMaximumLikelihoodGaussian) {
  Rng rng(4);
  const auto pts = Cluster(rng, Vector3d(1, -2, 0.5), 0.3, 200);
  // Independent: the sample mean and (biased) covariance, and the Gaussian log density summed.
  Vector3d mean = Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= pts.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  cov /= pts.size();
  double ll = 0;
  for (const auto& p : pts)
    ll += -0.5 * ((p - mean).dot(cov.inverse() * (p - mean)) + std::log(cov.determinant()) +
                  3 * std::log(2 * std::numbers::pi));
  const MixtureFit fit = FitMixture(pts, 1, 0, 1, /*ridge=*/0.0);
  EXPECT_NEAR(fit.log_likelihood, ll, 1e-6 * std::abs(ll));
  EXPECT_NEAR(fit.bic, -2 * ll + 9 * std::log(200.0), 1e-6 * std::abs(ll));
}

TEST(Mixture, BicTellsOneModeFromTwo) {
  Rng rng(5);
  EXPECT_EQ(ComponentsByBic(Cluster(rng, Vector3d(0, 0, -1), 0.1, 60)), 1);
  auto two = Cluster(rng, Vector3d(0, 0, -1), 0.1, 40);
  const auto other = Cluster(rng, Vector3d(1, 0, 0), 0.1, 40);
  two.insert(two.end(), other.begin(), other.end());
  EXPECT_EQ(ComponentsByBic(two), 2);
}

TEST(Diversity, ApproachSpreadHandValues) {
  EXPECT_NEAR(ApproachSpread({Vector3d(0, 0, -1), Vector3d(0, 0, -2)}), 0.0, 1e-12);  // unit vectors first
  EXPECT_NEAR(ApproachSpread({Vector3d(1, 0, 0), Vector3d(0, 1, 0)}), 1 - std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(ApproachSpread({Vector3d(1, 0, 0), Vector3d(-1, 0, 0)}), 1.0, 1e-12);
}

TEST(Diversity, OccupancyEntropyIsZeroForOnePlaceAndOneForAnEvenGrid) {
  EXPECT_NEAR(OccupancyEntropy(std::vector<Vector3d>(50, Vector3d(1, 2, 3))), 0.0, 1e-12);
  // One point at the centre of every cell of a 2×2×2 grid over [0,2]³: uniform, entropy 1.
  std::vector<Vector3d> even;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)
        for (int rep = 0; rep < 10; ++rep) even.emplace_back(0.5 + i, 0.5 + j, 0.5 + k);
  EXPECT_NEAR(OccupancyEntropy(even, 2), 1.0, 1e-12);
  // Three quarters in one cell, a quarter in another, of 8: (−¾ln¾ − ¼ln¼)/ln 8.
  std::vector<Vector3d> skew(30, Vector3d(0, 0, 0));
  skew.insert(skew.end(), 10, Vector3d(1, 1, 1));
  EXPECT_NEAR(OccupancyEntropy(skew, 2), (-0.75 * std::log(0.75) - 0.25 * std::log(0.25)) / std::log(8.0), 1e-12);
}

TEST(Diversity, ApproachIsTheLastTenCentimetresBeforeContact) {
  // 30 cm sideways along +x, then 20 cm down onto the contact in 1-cm steps: only the descent
  // counts. A second path ends in a 15-cm diagonal after the same sideways move.
  std::vector<Vector3d> down, diagonal;
  for (int i = 0; i <= 30; ++i) down.emplace_back(0.01 * i, 0, 0.2), diagonal.emplace_back(0.01 * i, 0, 0.2);
  for (int i = 1; i <= 20; ++i) down.emplace_back(0.3, 0, 0.2 - 0.01 * i);
  for (int i = 1; i <= 15; ++i) diagonal.emplace_back(0.3, 0.01 * i, 0.2 - 0.01 * i);
  Vector3d d;
  std::vector<bool> valid(down.size(), true);
  ASSERT_TRUE(ApproachDirection(down, valid, static_cast<int64_t>(down.size()) - 1, 0.10, &d));
  EXPECT_NEAR((d - Vector3d(0, 0, -1)).norm(), 0.0, 1e-9);
  valid.assign(diagonal.size(), true);
  ASSERT_TRUE(ApproachDirection(diagonal, valid, static_cast<int64_t>(diagonal.size()) - 1, 0.10, &d));
  EXPECT_NEAR((d - Vector3d(0, 1, -1).normalized()).norm(), 0.0, 1e-9);
  valid.assign(diagonal.size(), false);  // nothing tracked: no approach
  EXPECT_FALSE(ApproachDirection(diagonal, valid, static_cast<int64_t>(diagonal.size()) - 1, 0.10, &d));
}

TEST(Tracking, CountsDropoutsFlipsAndCoverage) {
  Recording r = testing::SmallRecording(10);  // hands at y = 0.1 f, camera 0.5 m behind: all in view
  // Left: tracked 1 1 0 0 1 0 1 1 1 1 → two dropouts; right always tracked.
  const uint8_t left[10] = {1, 1, 0, 0, 1, 0, 1, 1, 1, 1};
  std::copy(left, left + 10, r.left.tracked.begin());
  // Put the right hand 30 cm to the side, then swap the two tracks' positions at frame 8 only.
  for (int64_t t = 0; t < 10; ++t)
    for (int j = 0; j < kHandJoints; ++j) r.right.joints[(t * kHandJoints + j) * 7] += 0.3f;
  for (int j = 0; j < kHandJoints; ++j)
    std::swap(r.left.joints[(8 * kHandJoints + j) * 7], r.right.joints[(8 * kHandJoints + j) * 7]);
  const TrackingCounts c = MeasureTracking(r);
  EXPECT_EQ(c.dropouts, 2);
  EXPECT_NEAR(c.dropouts_per_s(), 2 / (2 * 10 / 30.0), 1e-12);
  // Frame pairs with both tracked: (1,0), (7,6), (8,7), (9,8); the swap shows at 8 and back at 9.
  EXPECT_EQ(c.both_tracked, 4);
  EXPECT_EQ(c.flips, 2);
  // The true palm (0, 0.1 f, 0.5) is 1 m in front of the camera and projects to v = 200·0.1 f + 112:
  // inside the 224-pixel image for f ≤ 5. Per hand 6 frames in view; of the left's, 3 are tracked.
  EXPECT_EQ(c.in_view, 12);
  EXPECT_EQ(c.in_view_valid, 9);
}

TEST(Diversity, ChainsCountGraspsBetweenResetsAndDemosPerEpisode) {
  Recording r = testing::SmallRecording(40);
  for (int64_t t = 0; t < 40; ++t) r.subtask[t] = static_cast<int16_t>((t % 20) / 10);  // a reset at 20
  Labels labels;
  labels.recordings = {"r"};
  for (uint32_t tc : {3u, 12u, 15u, 30u}) {
    GraspLabel g;
    g.t_c = tc;
    g.hand = 1;
    labels.grasps.push_back(g);
  }
  const DiversityInput in = GameplayDiversity(r, 0, labels);
  EXPECT_EQ(in.grasps_per_episode, (std::vector<int>{3, 1}));
  EXPECT_NEAR(MeasureDiversity(in).chain_length, 2.0, 1e-12);

  const DiversityInput demos = DemosDiversity(testing::SmallDemos(3, 20), "bowl_on_plate");
  EXPECT_EQ(demos.grasps_per_episode, (std::vector<int>{1, 1, 1}));
  ASSERT_EQ(demos.approaches.at("bowl_on_plate").size(), 3u);
  // The helper's end effector descends straight onto the grasp: the approach is −z.
  EXPECT_NEAR(demos.approaches.at("bowl_on_plate")[0].z(), -1.0, 1e-9);
}

}  // namespace
}  // namespace g2p::analysis
