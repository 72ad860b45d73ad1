// Liquids: pour angles, where poured volume goes, ladling, and exact conservation.
#include <gtest/gtest.h>

#include "tests/testing/kitchen.h"

#include <numbers>

#include "core/random/rng.h"
#include "sim_bullet/kitchen/liquid.h"

namespace g2p::kitchen {
namespace {

using Eigen::Vector3f;

using testing::At;

// Holds object i at p tilted by angle about +y (leaning toward +x) for `seconds` at 30 Hz.
void HoldTilted(KitchenWorld& w, Liquids& l, int i, const Vector3f& p, float angle, double seconds) {
  for (int k = 0; k < static_cast<int>(seconds * 30); ++k) {
    w.Hold(i, Eigen::Translation3f(p) * Eigen::AngleAxisf(angle, Vector3f::UnitY()));
    w.Step(1.0 / 30);
    l.Step(w, 1.0 / 30);
  }
}

class LiquidsTest : public ::testing::Test {
 protected:
  const Layout& layout = FindLayout("galley");
  const Vector3f spot{2.1f, -0.3f, 0.9f};
};

TEST_F(LiquidsTest, PourAngleFallsAsFillRises) {
  KitchenWorld w(layout, {At("jug", spot)});
  Liquids l(w);
  EXPECT_NEAR(l.PourAngle(0, 1.0), 0.0, 1e-12);
  double previous = 10;
  for (double f = 0; f <= 1.0; f += 0.1) {
    EXPECT_LT(l.PourAngle(0, f), previous);
    previous = l.PourAngle(0, f);
  }
  EXPECT_GT(l.PourAngle(0, 0.0), 1.2);  // a tall jug has to be tipped far to empty
}

TEST_F(LiquidsTest, UprightDoesNotPourTiltedPoursIntoTheBowlBelow) {
  KitchenWorld w(layout, {At("jug", spot + Vector3f(0, 0, 0.3f)), At("bowl", spot + Vector3f(0.18f, 0, 0.005f))});
  Liquids l(w);
  l.Set(0, 0.8 * l.capacity_ml(0));
  const double total = l.total_ml();
  HoldTilted(w, l, 0, spot + Vector3f(0, 0, 0.2f), 0.0f, 1.0);
  EXPECT_EQ(l.volume_ml(0), 0.8 * l.capacity_ml(0));
  // Tilted 1.3 rad toward +x, the spout (rim's low side) is 0.2·sin 1.3 + r ≈ 24 cm from the
  // jug's base: base 24 cm short of the bowl puts it over the bowl's opening.
  HoldTilted(w, l, 0, spot + Vector3f(-0.06f, 0, 0.12f), 1.3f, 1.0);
  EXPECT_LT(l.volume_ml(0), 0.8 * l.capacity_ml(0));
  EXPECT_GT(l.volume_ml(1), 50.0);
  EXPECT_GE(l.inflow_ml(1), l.volume_ml(1));  // a brim-full bowl spills at any tilt
  EXPECT_NEAR(l.total_ml(), total, 1e-9);
}

TEST_F(LiquidsTest, PouringOverNothingSpillsAndOverflowSpills) {
  KitchenWorld w(layout, {At("jug", spot + Vector3f(0, 0, 0.3f)), At("cup", spot + Vector3f(0.5f, 0.5f, 0.005f))});
  Liquids l(w);
  l.Set(0, l.capacity_ml(0));
  HoldTilted(w, l, 0, spot + Vector3f(0, -0.5f, 0.3f), 1.6f, 0.5);
  EXPECT_GT(l.spilled_ml(), 100.0);
  EXPECT_EQ(l.volume_ml(1), 0.0);
  EXPECT_NEAR(l.total_ml(), l.capacity_ml(0), 1e-9);
}

TEST_F(LiquidsTest, LadleScoopsFromThePotAndReleasesIntoTheBowl) {
  KitchenWorld w(layout, {At("pot", spot), At("ladle", spot + Vector3f(0, 0, 0.4f)),
                          At("bowl", spot + Vector3f(0, 0.5f, 0.005f))});
  Liquids l(w);
  l.Set(0, 2000);
  w.Step(0.5);
  const float pot_floor = w.Pose(0).translation().z() + 0.01f;
  // Dip the head (3 cm along the handle) into the soup, upright.
  for (int k = 0; k < 30; ++k) {
    w.Hold(1, Eigen::Isometry3f(Eigen::Translation3f(spot + Vector3f(-0.03f, 0, pot_floor - spot.z() + 0.01f))));
    w.Step(1.0 / 30);
    l.Step(w, 1.0 / 30);
  }
  EXPECT_NEAR(l.volume_ml(1), l.capacity_ml(1), 1e-9);
  EXPECT_NEAR(l.volume_ml(0), 2000 - l.capacity_ml(1), 1e-9);
  // Carry it over the bowl and tip it.
  const Vector3f over = w.Pose(2).translation() + Vector3f(-0.03f, 0, 0.12f);
  HoldTilted(w, l, 1, over, 1.5f, 1.0);
  EXPECT_GT(l.volume_ml(2), 0.5 * l.capacity_ml(1));
  EXPECT_NEAR(l.total_ml(), 2000, 1e-9);
}

TEST_F(LiquidsTest, TotalIsConservedUnderRandomHandling) {
  KitchenWorld w(layout, {At("jug", spot), At("bowl", spot + Vector3f(0, 0.3f, 0)),
                          At("cup", spot + Vector3f(0, -0.3f, 0)), At("wine_bottle", spot + Vector3f(0, 0.6f, 0))});
  Liquids l(w);
  l.Set(0, 1000);
  l.Set(3, 700);
  Rng rng(3);
  for (int k = 0; k < 300; ++k) {
    const int i = static_cast<int>(rng.Integer(0, 4));
    const Vector3f p = spot + Vector3f(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.4, 0.6), rng.Uniform(0.05, 0.4));
    w.Hold(i, Eigen::Translation3f(p) *
                  Eigen::AngleAxisf(rng.Uniform(0, 3.1),
                                    Vector3f(rng.Uniform(-1, 1), rng.Uniform(-1, 1), 0.1f).normalized()));
    w.Step(1.0 / 30);
    l.Step(w, 1.0 / 30);
    if (k % 7 == 0) w.Release(i);
  }
  EXPECT_GT(l.spilled_ml(), 0.0);
  EXPECT_NEAR(l.total_ml(), 1700.0, 1e-9);
}

}  // namespace
}  // namespace g2p::kitchen
