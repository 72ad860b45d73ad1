// The kitchen world: layouts, the catalogue, and physics that holds objects where they belong.
#include <gtest/gtest.h>

#include "tests/testing/kitchen.h"

#include "core/util/check.h"
#include "sim_bullet/kitchen/world.h"

namespace g2p::kitchen {
namespace {

using Eigen::Vector3f;

using testing::At;

TEST(Catalogue, CollisionStartsAtTheOriginLikeTheMesh) {
  // Object frames put the origin at the bottom centre: the lowest collision point and the
  // lowest mesh vertex are both at z = 0 (else objects rest sunk into, or floating over, things).
  for (const auto& k : Catalog()) {
    float lowest = 1e9f, mesh_lowest = 1e9f;
    for (const auto& p : k.parts) lowest = std::min(lowest, p.pose.translation().z() - p.half_extents.z());
    for (const auto& v : k.mesh.vertices) mesh_lowest = std::min(mesh_lowest, v.z());
    EXPECT_NEAR(lowest, 0.0f, 1e-4) << k.name;
    EXPECT_NEAR(mesh_lowest, 0.0f, 1e-4) << k.name;
    // and the collision covers the mesh's horizontal extent (to within a wall's thickness)
    float reach = 0, mesh_reach = 0;
    for (const auto& p : k.parts)
      reach = std::max(reach, p.pose.translation().head<2>().norm() + p.half_extents.head<2>().norm());
    for (const auto& v : k.mesh.vertices) mesh_reach = std::max(mesh_reach, v.head<2>().norm());
    EXPECT_GT(reach, 0.8f * mesh_reach) << k.name;
  }
}

TEST(Catalogue, FifteenKindsIncludingTheTargetTasksOnes) {
  EXPECT_GE(Catalog().size(), 14u);
  for (const char* k : {"bowl", "plate", "wine_bottle", "cream_cheese", "pot", "ladle"})
    EXPECT_NO_THROW(FindKind(k)) << k;
  for (const auto& k : Catalog()) {
    EXPECT_FALSE(k.name_zh.empty()) << k.name;
    EXPECT_FALSE(k.parts.empty()) << k.name;
    EXPECT_GT(k.mass_kg, 0) << k.name;
  }
  try {
    FindKind("spoon");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown object kind 'spoon'. Available: bowl, plate"), std::string::npos);
  }
}

TEST(Layouts, ThreeWithTheFixturesRegionsAndStationsRecipesNeed) {
  ASSERT_GE(Layouts().size(), 3u);
  for (const auto& l : Layouts()) {
    for (const char* r : {"counter", "stove", "sink", "shelf", "cabinet_top", "board_area"})
      EXPECT_NO_THROW(l.region(r)) << l.name << r;
    for (const char* s : {"counter", "stove", "sink", "shelf"}) EXPECT_NO_THROW(l.station(s)) << l.name << s;
    EXPECT_GE(l.spawn_points.size(), 8u) << l.name;
  }
}

TEST(KitchenWorld, EveryKindSettlesOnTheCounterWithoutExploding) {
  const Layout& l = FindLayout("galley");
  std::vector<ObjectSpec> specs;  // two rows 0.3 m apart along the counter, clear of the cabinet
  for (size_t i = 0; i < Catalog().size(); ++i)
    specs.push_back(At(Catalog()[i].name, Vector3f(i % 2 ? 2.0f : 2.3f, -1.35f + 0.3f * (i / 2), 0.93f)));
  specs.back().pose.translation().x() = 2.0f;  // the 15th, past the cabinet's row
  KitchenWorld w(l, specs);
  w.Step(3.0);
  for (int i = 0; i < w.objects(); ++i) {
    const Vector3f p = w.Pose(i).translation();
    EXPECT_NEAR(p.z(), 0.9f, 0.35f) << w.spec(i).kind;  // on the counter (or on what fell beneath it)
    EXPECT_LT(w.Velocity(i).norm(), 0.05f) << w.spec(i).kind;
    EXPECT_TRUE(l.region("counter").Contains(p + Vector3f(0, 0, 0.01f)) || p.z() > 0.9f) << w.spec(i).kind;
  }
}

TEST(KitchenWorld, ATomatoDroppedIntoABowlStaysInside) {
  const Layout& l = FindLayout("galley");
  const Vector3f spot = l.spawn_points[3];
  KitchenWorld w(l, {At("bowl", spot + Vector3f(0, 0, 0.005f)), At("tomato", spot + Vector3f(0, 0, 0.15f))});
  w.Step(2.0);
  const Vector3f bowl = w.Pose(0).translation(), tomato = w.Pose(1).translation();
  EXPECT_LT((tomato - bowl).head<2>().norm(), 0.05f);
  EXPECT_GT(tomato.z(), bowl.z());
  EXPECT_LT(tomato.z(), bowl.z() + 0.05f);  // inside, not perched on the rim
}

TEST(KitchenWorld, HeldObjectsFollowTheHandThenFall) {
  const Layout& l = FindLayout("island");
  KitchenWorld w(l, {At("cup", l.spawn_points[0] + Vector3f(0, 0, 0.005f))});
  w.Step(0.5);
  const Eigen::Isometry3f lifted =
      Eigen::Translation3f(w.Pose(0).translation() + Vector3f(0, 0, 0.3f)) * Eigen::AngleAxisf(0.5f, Vector3f::UnitX());
  for (int k = 0; k < 30; ++k) {
    w.Hold(0, lifted);
    w.Step(1.0 / 30);
  }
  EXPECT_TRUE(w.held(0));
  EXPECT_TRUE(w.Pose(0).isApprox(lifted, 1e-4f));
  w.Release(0);
  w.Step(2.0);
  EXPECT_FALSE(w.held(0));
  EXPECT_NEAR(w.Pose(0).translation().z(), 0.9f, 0.1f);
}

TEST(KitchenWorld, AnObjectThatLeavesTheKitchenComesBackWhereItStarted) {
  const Layout& l = FindLayout("galley");
  const Vector3f start = l.spawn_points[2] + Vector3f(0, 0, 0.005f);
  KitchenWorld w(l, {At("plate", start)});
  // Carried off the floor's edge and let go: it falls past the floor, then respawns.
  w.Hold(0, Eigen::Isometry3f(Eigen::Translation3f(3.0f, 0.0f, 0.5f)));
  w.Step(1.0 / 30);
  w.Release(0);
  for (int k = 0; k < 60 && w.respawns() == 0; ++k) {
    EXPECT_GT(w.Pose(0).translation().z(), KitchenWorld::kFallenBelowZ - 0.2f);
    w.Step(1.0 / 30);
  }
  EXPECT_EQ(w.respawns(), 1);
  w.Step(1.0);
  EXPECT_LT((w.Pose(0).translation() - start).norm(), 0.02f);
}

TEST(KitchenWorld, SameInputsSameBits) {
  const Layout& l = FindLayout("l_shape");
  auto run = [&] {
    KitchenWorld w(l, {At("pot", l.spawn_points[1] + Vector3f(0, 0, 0.05f)),
                       At("onion", l.spawn_points[1] + Vector3f(0.01f, 0, 0.4f))});
    w.Step(1.5);
    return std::make_pair(w.Pose(0).matrix(), w.Pose(1).matrix());
  };
  const auto a = run(), b = run();
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
}

}  // namespace
}  // namespace g2p::kitchen
