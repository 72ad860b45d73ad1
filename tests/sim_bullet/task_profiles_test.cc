// The scene profiles and the operators: the libero profile holds LIBERO-Goal's object sizes,
// spans and fixed yaws (numbers read from LIBERO's assets and its 50 stored init states per
// task, docs/tasks.md), the wide profile keeps the turned cheese, and a consistent operator's
// free choices stay close while a diverse one's spread.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {
namespace {

// An object's axis-aligned extent in its own frame, from the vertices the renderer draws.
Eigen::Vector3f Extent(const kitchen::ObjectKind& k) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
  for (const auto& v : k.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return hi - lo;
}

// The width of a lathed object's mesh among vertices at heights in [z0, z1].
float WidthBetween(const kitchen::ObjectKind& k, float z0, float z1) {
  float r = 0;
  for (const auto& v : k.mesh.vertices)
    if (v.z() >= z0 && v.z() <= z1) r = std::max(r, std::hypot(v.x(), v.y()));
  return 2 * r;
}

double Yaw(const Eigen::Isometry3f& p) {
  return std::atan2(p.linear()(1, 0), p.linear()(0, 0));
}

TEST(TaskProfiles, LiberoProfileHasLiberoSizes) {
  const TaskInstance env(FindTask("cheese_in_bowl", {"libero"}), 7);
  const auto& w = env.world();
  const auto cm = [](float m) {
    return 100 * m;
  };
  const Eigen::Vector3f cheese = Extent(w.kind(env.Find("cream_cheese")));
  EXPECT_NEAR(cm(cheese.x()), 8.1, 0.1);  // the long side along world x at yaw 0
  EXPECT_NEAR(cm(cheese.y()), 4.3, 0.1);
  EXPECT_NEAR(cm(cheese.z()), 1.8, 0.1);
  const auto& bottle = w.kind(env.Find("wine_bottle"));
  EXPECT_NEAR(cm(Extent(bottle).z()), 15.8, 0.1);
  EXPECT_GE(cm(WidthBetween(bottle, 0, 0.07f)), 4.3);
  EXPECT_LE(cm(WidthBetween(bottle, 0, 0.07f)), 4.8);
  EXPECT_GE(cm(WidthBetween(bottle, 0.095f, 0.158f)), 1.0);  // the neck
  EXPECT_LE(cm(WidthBetween(bottle, 0.095f, 0.158f)), 1.4);
  EXPECT_NEAR(cm(Extent(w.kind(env.Find("bowl"))).x()), 10.7, 0.15);
  EXPECT_NEAR(cm(Extent(w.kind(env.Find("bowl"))).z()), 5.1, 0.1);
  EXPECT_NEAR(cm(Extent(w.kind(env.Find("plate"))).x()), 13.8, 0.15);
  EXPECT_NEAR(cm(Extent(w.kind(env.Find("plate"))).z()), 1.9, 0.1);
  // The game's kitchen keeps real-world sizes: the wide profile's box is the catalogue's.
  const TaskInstance wide(FindTask("cheese_in_bowl", {"wide"}), 7);
  EXPECT_NEAR(cm(Extent(wide.world().kind(wide.Find("cream_cheese"))).x()), 10.0, 0.1);
}

// Over 50 task seeds, each object's x, y span and its yaws: LIBERO's init states vary positions by
// about 3 cm per axis (the cheese about 4) and never turn a movable object.
TEST(TaskProfiles, LiberoSpansAndFixedYawsWideTurnsTheCheese) {
  for (const auto& task : {"bottle_on_cabinet", "cheese_in_bowl", "bowl_on_plate"}) {
    for (const std::string variation : {"libero", "wide"}) {
      const TaskSpec& spec = FindTask(task, {variation});
      std::map<std::string, Eigen::Vector2d> lo, hi;
      std::map<std::string, double> yaw_lo, yaw_hi;
      for (uint64_t seed = 0; seed < 50; ++seed) {
        const TaskInstance env(spec, seed);
        for (int i = 0; i < env.world().objects(); ++i) {
          const std::string& k = env.world().spec(i).kind;
          const Eigen::Isometry3f p = env.world().spec(i).pose;  // as placed, before settling
          const Eigen::Vector2d xy = p.translation().head<2>().cast<double>();
          lo[k] = seed ? lo[k].cwiseMin(xy) : xy, hi[k] = seed ? hi[k].cwiseMax(xy) : xy;
          yaw_lo[k] = seed ? std::min(yaw_lo[k], Yaw(p)) : Yaw(p),
          yaw_hi[k] = seed ? std::max(yaw_hi[k], Yaw(p)) : Yaw(p);
        }
      }
      for (const auto& [k, l] : lo) {
        const Eigen::Vector2d span = 100 * (hi[k] - l);  // cm
        const double yaw_span = yaw_hi[k] - yaw_lo[k];
        SCOPED_TRACE(std::string(task) + " " + variation + " " + k);
        if (variation == "libero") {
          const double expected = k == "cream_cheese" ? 4.0 : 3.0;
          EXPECT_GT(span.minCoeff(), 0.8 * expected);
          EXPECT_LE(span.maxCoeff(), expected + 0.01);
          EXPECT_EQ(yaw_span, 0.0);
        } else if (k == "cream_cheese") {
          EXPECT_GT(yaw_span, 1.0);  // ±0.6 rad
        }
      }
    }
  }
}

TEST(TaskProfiles, LiberoJittersFixturesAndTheArmsStart) {
  const TaskSpec& spec = FindTask("bottle_on_cabinet");
  ASSERT_EQ(spec.variation(), "libero");  // the LIBERO-Goal replicas' default
  const TaskInstance a(spec, 1), b(spec, 2);
  const auto cabinet = [](const TaskInstance& e) {
    for (const auto& f : e.world().layout().fixtures)
      if (f.name == "cabinet") return f.centre;
    return Eigen::Vector3f(Eigen::Vector3f::Constant(1e9f));
  };
  EXPECT_GT((cabinet(a) - cabinet(b)).norm(), 1e-4f);
  EXPECT_LE((cabinet(a) - cabinet(b)).cwiseAbs().maxCoeff(), 0.02f);
  EXPECT_GT((a.arm().q() - b.arm().q()).norm(), 1e-3);
  const TaskInstance w1(FindTask("bottle_on_cabinet", {"wide"}), 1), w2(FindTask("bottle_on_cabinet", {"wide"}), 2);
  EXPECT_EQ(cabinet(w1), cabinet(w2));
}

// lab_narrow: the lab scenes with every position span cut to LIBERO-Goal's ±1.5 cm, from the same
// draws (the stream after a scene is the same under both profiles, so the lab profile's scenes,
// and every store's lab demos, are what they were). Over 50 seeds each object's x and y spread at
// most 3 cm under lab_narrow; under lab the tomato, the cup and the bowl spread wider.
TEST(TaskProfiles, LabNarrowCutsEverySpanToLiberosFromTheSameDraws) {
  for (const char* task : {"pick_place", "pour", "tool_use"}) {
    const TaskSpec &lab = FindTask(task, {"lab"}), &narrow = FindTask(task, {"lab_narrow"});
    EXPECT_NE(lab.SettingKey(), narrow.SettingKey()) << task;
    std::vector<Eigen::AlignedBox2f> spread_lab, spread_narrow;
    for (uint64_t seed = 0; seed < 50; ++seed) {
      Rng a(seed), b(seed);
      const Scene wide = lab.Sample(a), cut = narrow.Sample(b);
      ASSERT_EQ(wide.objects.size(), cut.objects.size());
      EXPECT_EQ(a.Uniform(0, 1), b.Uniform(0, 1)) << task << ": both profiles draw as often";
      spread_lab.resize(wide.objects.size());
      spread_narrow.resize(cut.objects.size());
      for (size_t i = 0; i < wide.objects.size(); ++i) {
        spread_lab[i].extend(Eigen::Vector2f(wide.objects[i].pose.translation().head<2>()));
        spread_narrow[i].extend(Eigen::Vector2f(cut.objects[i].pose.translation().head<2>()));
      }
    }
    float widest_lab = 0;
    for (size_t i = 0; i < spread_lab.size(); ++i) {
      EXPECT_LE(spread_narrow[i].sizes().maxCoeff(), 0.03f + 1e-5f) << task << " object " << i;
      widest_lab = std::max(widest_lab, spread_lab[i].sizes().maxCoeff());
    }
    if (std::string(task) != "tool_use") EXPECT_GT(widest_lab, 0.06f) << task;
  }
}

TEST(TaskProfiles, UnknownSettingsNameTheTaskAndTheChoices) {
  try {
    FindTask("pour", {"libero"});
    FAIL() << "the primitives have no libero profile";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("variation of pour"), std::string::npos) << m;
    EXPECT_NE(m.find("lab"), std::string::npos) << m;
  }
  EXPECT_THROW(FindTask("cheese_in_bowl", {"", "sloppy"}), std::exception);
  EXPECT_EQ(&FindTask("cheese_in_bowl", {}), &FindTask("cheese_in_bowl"));
  EXPECT_EQ(&FindTask("cheese_in_bowl", {"wide", "diverse"}), &FindTask("cheese_in_bowl", {"wide", "diverse"}));
  EXPECT_NE(FindTask("cheese_in_bowl", {"wide"}).SettingKey(), FindTask("cheese_in_bowl").SettingKey());
}

// The closing direction's yaw of a plan's grasp waypoint (the fourth: over, above, down, close).
double GraspYaw(const TaskInstance& env, OperatorStyle style, uint64_t seed) {
  Rng rng(seed, 0xd3e0);
  Operator op(style, rng);
  const std::vector<Waypoint> plan = env.spec().Plan(env, op);
  const Eigen::Vector3d closing = plan.at(3).tcp.linear().col(1);
  // A parallel gripper is the same under a half turn: the yaw modulo π, in (−π/2, π/2].
  double yaw = std::atan2(-closing.x(), closing.y());
  while (yaw > std::numbers::pi / 2) yaw -= std::numbers::pi;
  while (yaw <= -std::numbers::pi / 2) yaw += std::numbers::pi;
  return yaw;
}

// The circular standard deviation of angles that repeat every π (a grasp's yaw), in radians.
double Spread(const std::vector<double>& v) {
  double c = 0, s = 0;
  for (double x : v) c += std::cos(2 * x) / v.size(), s += std::sin(2 * x) / v.size();
  return std::sqrt(-2 * std::log(std::hypot(c, s))) / 2;
}

// On a round bottle or tomato the grasp's turn is free: the consistent operator holds it the same
// way each time (within its jitter), the diverse one anywhere over its range. On the cheese the turn
// follows the box, whichever operator.
TEST(TaskProfiles, AConsistentOperatorsFreeChoicesStayCloseWhatIsSeenStillDecides) {
  for (const auto& task : {"bottle_on_cabinet", "pick_place"}) {
    std::vector<double> consistent, diverse;
    for (uint64_t seed = 0; seed < 30; ++seed) {
      const TaskInstance env(FindTask(task), seed);
      consistent.push_back(GraspYaw(env, OperatorStyle::kConsistent, seed));
      diverse.push_back(GraspYaw(env, OperatorStyle::kDiverse, seed));
    }
    EXPECT_LT(Spread(consistent), 0.25) << task;
    EXPECT_GT(Spread(diverse), 0.4) << task;
  }
  std::vector<double> box, hand;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const TaskInstance env(FindTask("cheese_in_bowl", {"wide"}), seed);
    box.push_back(Yaw(env.world().Pose(env.Find("cream_cheese"))));
    hand.push_back(GraspYaw(env, OperatorStyle::kConsistent, seed));
  }
  for (size_t i = 0; i < box.size(); ++i) EXPECT_NEAR(hand[i], box[i], 0.13) << i;
}

}  // namespace
}  // namespace g2p::tasks
