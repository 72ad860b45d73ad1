// Recipes, predicates and the campaign.
#include <gtest/gtest.h>

#include "tests/testing/kitchen.h"

#include <set>

#include "sim_bullet/kitchen/game.h"
#include "sim_bullet/kitchen/recipes.h"

namespace g2p::kitchen {
namespace {

using Eigen::Vector3f;

TEST(Recipes, EightOrMoreOverAllPrimitivesAndPredicates) {
  ASSERT_GE(Recipes().size(), 8u);
  std::set<Primitive> primitives;
  std::set<PredicateKind> predicates;
  const Layout& l = Layouts()[0];
  for (const auto& r : Recipes()) {
    EXPECT_FALSE(r.name_zh.empty());
    for (const auto& o : r.objects) {
      EXPECT_NO_THROW(FindKind(o.kind)) << r.name;
      EXPECT_NO_THROW(l.region(o.region)) << r.name;
    }
    for (const auto& s : r.subtasks) {
      primitives.insert(s.primitive);
      predicates.insert(s.predicate);
      EXPECT_FALSE(s.prompt_en.empty());
      EXPECT_FALSE(s.prompt_zh.empty());
      EXPECT_NE(s.prompt_zh, s.prompt_en);
      // Whatever a subtask names exists in the recipe's scene.
      bool has_object = s.object == "ingredient";
      for (const auto& o : r.objects) has_object = has_object || o.kind == s.object;
      EXPECT_TRUE(has_object) << r.name << ": " << s.object;
    }
  }
  EXPECT_EQ(primitives.size(), 3u);
  EXPECT_EQ(predicates.size(), 3u);
  EXPECT_EQ(FindRecipe("tomato_soup").subtasks[1].prompt_zh, "把番茄放进锅里。");
}

using testing::At;

TEST(Predicates, SpatialCountAndVolumeFollowTheScene) {
  const Layout& l = FindLayout("galley");
  const Vector3f c(2.1f, -0.3f, 0.9f);
  KitchenWorld w(l, {At("bowl", c), At("tomato", c + Vector3f(0, 0, 0.1f)), At("onion", c + Vector3f(0, 0.3f, 0.0f)),
                     At("carrot", c + Vector3f(0, -0.3f, 0)), At("jug", c + Vector3f(0, 0.6f, 0))});
  Liquids liquids(w);
  w.Step(1.5);
  const PredicateContext ctx{w, liquids, 0.0};
  Subtask in_bowl;
  in_bowl.object = "tomato";
  in_bowl.target = "bowl";
  EXPECT_TRUE(Satisfied(in_bowl, ctx));
  in_bowl.object = "onion";
  EXPECT_FALSE(Satisfied(in_bowl, ctx));
  Subtask on_counter;
  on_counter.object = "carrot";
  on_counter.target = "counter";
  EXPECT_TRUE(Satisfied(on_counter, ctx));
  on_counter.target = "stove";
  EXPECT_FALSE(Satisfied(on_counter, ctx));
  // The onion lies on the cutting area: part of the counter top, but not "on the counter".
  on_counter.object = "onion";
  on_counter.target = "board_area";
  EXPECT_TRUE(Satisfied(on_counter, ctx));
  on_counter.target = "counter";
  EXPECT_FALSE(Satisfied(on_counter, ctx));
  Subtask count;
  count.predicate = PredicateKind::kCount;
  count.object = "ingredient";
  count.target = "bowl";
  count.count = 1;
  EXPECT_TRUE(Satisfied(count, ctx));
  count.count = 2;
  EXPECT_FALSE(Satisfied(count, ctx));
  Subtask volume;
  volume.predicate = PredicateKind::kVolume;
  volume.target = "bowl";
  volume.volume_ml = 100;
  EXPECT_FALSE(Satisfied(volume, ctx));
}

TEST(Campaign, CuisinesUnlockAndTheStoryBranches) {
  Campaign a(1), b(1);
  EXPECT_TRUE(a.unlocked("home"));
  EXPECT_FALSE(a.unlocked("chinese"));
  std::vector<std::string> seq_a, seq_b;
  int unlocks = 0;
  for (int k = 0; k < 8; ++k) {
    const std::string r = a.NextRecipe();
    seq_a.push_back(r);
    seq_b.push_back(b.NextRecipe());
    const bool ok = k != 3;  // one failed attempt
    for (const auto& e : a.Finish(r, ok, 120, k * 100)) unlocks += e.kind == GameEvent::kUnlock;
    b.Finish(seq_b.back(), ok, 120, k * 100);
    if (k == 3) {
      EXPECT_EQ(a.NextRecipe(), r) << "a failure is retried once";
      b.NextRecipe();
    }
  }
  EXPECT_EQ(seq_a, seq_b);  // seeded
  EXPECT_GE(unlocks, 3);
  EXPECT_TRUE(a.unlocked("chinese"));
  EXPECT_GT(a.score(), 0);
  for (const auto& r : seq_a) {
    bool in_open = false;
    for (const auto& c : a.cuisines())
      for (const auto& name : c.recipes) in_open = in_open || name == r;
    EXPECT_TRUE(in_open);
  }
}

}  // namespace
}  // namespace g2p::kitchen
