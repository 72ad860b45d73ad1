// The task replicas: LIBERO's On predicate, scripted demonstrators that succeed, a zero policy
// that does not, replays that reproduce, and determinism.
#include <gtest/gtest.h>

#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/predicates.h"
#include "sim_bullet/tasks/rollout.h"
#include "tests/testing/kitchen.h"

namespace g2p::tasks {
namespace {

TEST(Predicates, OnNeedsContactAboveAndWithinThreeCentimetres) {
  const kitchen::Layout& l = kitchen::FindLayout("galley");
  const Eigen::Vector3f spot = l.spawn_points[3];
  // Centred: on. Six centimetres off: resting on the plate's rim, above it and touching, not on.
  for (const float dx : {0.0f, 0.06f}) {
    kitchen::KitchenWorld w(l, {testing::At("plate", spot + Eigen::Vector3f(0, 0, 0.002f)),
                                testing::At("bowl", spot + Eigen::Vector3f(dx, 0, 0.03f))});
    w.Step(1.0);
    const bool on = OnObject(w, 1, 0);
    EXPECT_EQ(on, dx < 0.03f) << "offset " << dx;
    EXPECT_TRUE(w.ObjectsTouch(1, 0)) << "offset " << dx;  // so only the distance decides
    EXPECT_FALSE(OnObject(w, 0, 1));                       // the plate is under the bowl, not on it
  }
}

TEST(Tasks, SixNamesAndLiberoGoalsOnOneScene) {
  std::vector<std::string> names;
  for (const auto& t : Tasks()) names.push_back(t->name());
  EXPECT_EQ(names, (std::vector<std::string>{"bottle_on_cabinet", "cheese_in_bowl", "bowl_on_plate", "pick_place",
                                             "pour", "tool_use"}));
  EXPECT_EQ(FindTask("bowl_on_plate").layout().name, "libero_goal");
  EXPECT_EQ(FindTask("cheese_in_bowl").prompt(), "put the cream cheese in the bowl");
  EXPECT_THROW(FindTask("bowl_on_plates"), std::exception);
}

RolloutResult RunPolicy(const TaskSpec& t, uint64_t seed, Policy& p, Demo* demo = nullptr) {
  TaskInstance env(t, seed);
  RolloutOptions o;
  o.record = demo != nullptr;
  return Rollout(env, p, o, demo);
}

TEST(Tasks, ScriptedDemonstratorsSucceedAndZeroActionsDoNot) {
  for (const auto& t : Tasks()) {
    int ok = 0, zero_ok = 0;
    for (uint64_t seed = 0; seed < 20; ++seed) {
      TaskInstance env(*t, seed);
      ScriptedDemonstrator scripted(env, seed);
      ok += Rollout(env, scripted, {}).success;
      ZeroPolicy zero;
      zero_ok += RunPolicy(*t, seed, zero).success;
    }
    EXPECT_GE(ok, 18) << t->name();
    EXPECT_EQ(zero_ok, 0) << t->name();
  }
}

// A scripted demo of task seed `seed`, recorded as `g2p demos` records one (without the steps past success).
RolloutResult RecordScripted(const TaskSpec& t, uint64_t seed, Demo* demo) {
  TaskInstance env(t, seed);
  ScriptedDemonstrator scripted(env, seed);
  RolloutOptions o;
  o.record = true;
  return Rollout(env, scripted, o, demo);
}

// A demo's first `steps` actions, for a ReplayPolicy.
std::vector<robot::Action> ActionsOf(const Demo& d, int64_t steps) {
  std::vector<robot::Action> a(steps);
  for (int64_t s = 0; s < steps; ++s) std::copy_n(&d.actions[s * 7], 7, a[s].begin());
  return a;
}

TEST(Tasks, ReplayingADemoReproducesItAndItsGraspTruth) {
  const TaskSpec& t = FindTask("cheese_in_bowl");
  Demo demo;
  const RolloutResult first = RecordScripted(t, 5, &demo);
  ASSERT_TRUE(first.success);
  EXPECT_EQ(demo.steps, first.steps);
  EXPECT_EQ(demo.seed, 5);
  EXPECT_EQ(demo.agentview_rgb.size(), static_cast<size_t>(first.steps * kImageSize * kImageSize * 3));
  ASSERT_EQ(demo.grasps.size(), 1u);  // the cheese, once
  EXPECT_TRUE(demo.grasps[0].valid);
  ReplayPolicy replay(ActionsOf(demo, demo.steps));
  Demo again;
  const RolloutResult second = RunPolicy(t, 5, replay, &again);
  EXPECT_TRUE(second.success);
  EXPECT_EQ(second.steps, first.steps);
  EXPECT_EQ(again.states, demo.states);  // bit for bit: the same seed and actions, the same world
}

// A rollout's outcome says what it did with the task's object: the scripted demonstrator holds
// it and succeeds; zero actions grasp nothing; bowl_on_plate's demo replayed in cheese_in_bowl's
// world (the same scene and seed) holds the bowl, another object than the cheese; and the cheese
// demo cut before its release holds the target without finishing.
TEST(Tasks, OutcomesTellWhatTheGripperHeld) {
  const TaskSpec& cheese = FindTask("cheese_in_bowl");
  for (const auto& t : Tasks()) ASSERT_GE(TaskInstance(*t, 0).Find(t->target_object()), 0) << t->name();
  Demo demo, bowl_demo;
  const RolloutResult scripted = RecordScripted(cheese, 5, &demo);
  ASSERT_EQ(scripted.outcome(), Outcome::kSuccess);
  EXPECT_EQ(scripted.releases, 1) << "let go once, into the bowl";
  ZeroPolicy zero;
  EXPECT_EQ(RunPolicy(cheese, 5, zero).outcome(), Outcome::kNoGrasp);
  ASSERT_TRUE(RecordScripted(FindTask("bowl_on_plate"), 5, &bowl_demo).success);
  ReplayPolicy other(ActionsOf(bowl_demo, bowl_demo.steps));
  const RolloutResult wrong = RunPolicy(cheese, 5, other);
  EXPECT_EQ(wrong.outcome(), Outcome::kHeldOther);
  EXPECT_FALSE(wrong.held_target);
  ASSERT_EQ(demo.grasps.size(), 1u);
  ReplayPolicy cut(ActionsOf(demo, demo.grasps[0].frame + 5));  // grasped, then zeros: held, never placed
  const RolloutResult held = RunPolicy(cheese, 5, cut);
  EXPECT_EQ(held.outcome(), Outcome::kHeldTarget);
  EXPECT_FALSE(held.held_other);
  EXPECT_EQ(held.releases, 1) << "zero actions open the gripper (a command <= 0): the cheese is let go";
  EXPECT_STREQ(OutcomeName(held.outcome()), "held_target");
}

// The evaluation truth a demo records: one mask centroid per object and step, where the object is
// seen — near the projection of its mesh's bounding-box centre while nothing covers it, and the
// grasped object's centroid near the contact's projection at the grasp.
TEST(Tasks, DemosRecordEachObjectsMaskCentroid) {
  const TaskSpec& t = FindTask("cheese_in_bowl");
  Demo demo;
  ASSERT_TRUE(RecordScripted(t, 5, &demo).success);
  const TaskInstance first(t, 5);  // the camera and the objects as at step 0
  const int m = first.world().objects();
  ASSERT_EQ(demo.centroid_objects, m);
  ASSERT_EQ(demo.object_centroids.size(), static_cast<size_t>(demo.steps * m * 3));
  const render::Camera camera = t.PolicyCamera(first);
  int seen = 0;
  for (int i = 0; i < m; ++i) {
    const float* c = &demo.object_centroids[3 * i];
    const kitchen::KitchenWorld& w = first.world();
    Eigen::AlignedBox3f box;
    for (const Eigen::Vector3f& v : w.kind(i).mesh.vertices) box.extend(v * w.spec(i).scale);
    const Eigen::Vector3d p = (w.Pose(i) * box.center()).cast<double>();
    std::array<float, 2> uv;
    if (c[2] < 40 || !ProjectToImage(camera, p, &uv)) continue;
    ++seen;
    EXPECT_NEAR(c[0] * kImageSize, uv[0], 6) << i;
    EXPECT_NEAR(c[1] * kImageSize, uv[1], 6) << i;
  }
  EXPECT_GE(seen, 2);
  const DemoGrasp& g = demo.grasps.at(0);
  const float* held = &demo.object_centroids[(g.frame * m + first.Find("cream_cheese")) * 3];
  ASSERT_GT(held[2], 0) << "the grasped object is in view at the grasp";
  EXPECT_NEAR(held[0] * kImageSize, g.uv[0], 8);
  EXPECT_NEAR(held[1] * kImageSize, g.uv[1], 8);
}

// A demo recorded past success holds the release and the retreat: the same steps to success,
// `after_success` more steps recorded, done only at the last, and the gripper open through them.
TEST(Tasks, RecordingPastSuccessKeepsTheReleaseAndTheRetreat) {
  // The diverse operator never hesitates, so its release is one step: the one the task succeeds at.
  const TaskSpec& t = FindTask("bottle_on_cabinet", {"", "diverse"});
  Demo cut, full;
  RolloutOptions o;
  o.record = true;
  TaskInstance a(t, 3), b(t, 3);
  ScriptedDemonstrator da(a, 3), db(b, 3);
  const RolloutResult at = Rollout(a, da, o, &cut);
  o.after_success = 10;
  const RolloutResult past = Rollout(b, db, o, &full);
  ASSERT_TRUE(at.success);
  EXPECT_TRUE(past.success) << "the bottle stays on the cabinet after the retreat";
  EXPECT_EQ(past.steps, at.steps) << "steps to the first success";
  EXPECT_EQ(cut.steps, at.steps);
  EXPECT_EQ(full.steps, at.steps + 10);
  EXPECT_EQ(cut.dones.back(), 1);
  EXPECT_EQ(full.dones[at.steps - 1], 0);
  EXPECT_EQ(full.dones.back(), 1);
  int open = 0;
  for (int64_t s = at.steps - 1; s < full.steps; ++s) open += full.actions[s * 7 + 6] < 0;
  EXPECT_EQ(open, 11) << "the step that released, and every one after it";
  int64_t first_close = 0;
  while (first_close < cut.steps && cut.actions[first_close * 7 + 6] < 0) ++first_close;
  ASSERT_LT(first_close, cut.steps);
  int open_in_cut = 0;
  for (int64_t s = first_close; s + 1 < cut.steps; ++s) open_in_cut += cut.actions[s * 7 + 6] < 0;
  EXPECT_EQ(open_in_cut, 0) << "cut at success, the demo's only release after the grasp is its last step";
}

}  // namespace
}  // namespace g2p::tasks
