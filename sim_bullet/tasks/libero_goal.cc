// The LIBERO-Goal replicas: one scene (table, wooden cabinet, flat stove, wine rack; black bowl,
// plate, cream cheese, wine bottle) and three goals with LIBERO's On predicate (docs/formats.md).
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <numbers>

#include "core/util/check.h"

#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/pick_place_plan.h"
#include "sim_bullet/tasks/predicates.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr float kTable = 0.9f;  // table top
const Vector3f kCabinetCentre(-0.1f, -0.36f, kTable + 0.06f), kCabinetHalf(0.11f, 0.13f, 0.06f);
// LIBERO's cabinet top_side site: a 0.125 × 0.094 m face on the cabinet's top.
const Vector2d kSiteHalf(0.0625, 0.047);

const kitchen::Layout& GoalScene() {
  static const kitchen::Layout l = [] {
    kitchen::Layout s;
    s.name = "libero_goal";
    s.fixtures = {
        {"floor", Vector3f(0, 0, -0.02f), Vector3f(2.0f, 2.0f, 0.02f), Vector3f(0.45f, 0.4f, 0.35f)},
        {"table", Vector3f(0, 0, kTable / 2), Vector3f(0.45f, 0.65f, kTable / 2), Vector3f(0.6f, 0.45f, 0.3f)},
        {"cabinet", kCabinetCentre, kCabinetHalf, Vector3f(0.55f, 0.36f, 0.2f)},
        {"stove", Vector3f(0.2f, 0.32f, kTable + 0.005f), Vector3f(0.11f, 0.11f, 0.005f),
         Vector3f(0.12f, 0.12f, 0.12f)},
        {"wine_rack", Vector3f(0.33f, -0.02f, kTable + 0.08f), Vector3f(0.05f, 0.1f, 0.08f),
         Vector3f(0.35f, 0.22f, 0.12f)}};
    return s;
  }();
  return l;
}

kitchen::ObjectSpec Place(const std::string& kind, double x, double y, double yaw, const Vector3f& colour) {
  kitchen::ObjectSpec s;
  s.kind = kind;
  s.colour = colour;
  s.pose = Eigen::Translation3f(static_cast<float>(x), static_cast<float>(y), kTable + 0.002f) *
           Eigen::AngleAxisf(static_cast<float>(yaw), Vector3f::UnitZ());
  return s;
}

// LIBERO's objects at the sizes of their collision geometry (docs/tasks.md): the cream cheese a
// flat 8.1 × 4.3 × 1.8 cm box, the wine bottle 15.8 cm tall (body 4.6 cm wide, shoulders at
// 8–9 cm, neck 1.2 cm), the bowl 10.7 × 5.1 cm, the plate 13.8 × 1.9 cm. The game keeps the
// kitchen's real-world sizes; that gap is part of the transfer, as in the paper.
std::shared_ptr<const kitchen::ObjectKind> LiberoShape(const std::string& kind) {
  static const std::map<std::string, std::shared_ptr<const kitchen::ObjectKind>> shapes = [] {
    using K = kitchen::ObjectKind;
    std::map<std::string, std::shared_ptr<const K>> m;
    m["cream_cheese"] = std::make_shared<K>(kitchen::BoxKind("cream_cheese", {0.0405f, 0.0215f, 0.009f}));
    m["wine_bottle"] = std::make_shared<K>(kitchen::BottleKind("wine_bottle", 0.023f, 0.08f, 0.09f, 0.006f, 0.158f));
    m["bowl"] = std::make_shared<K>(kitchen::VesselKind("bowl", 0.0285f, 0.0535f, 0.051f));
    m["plate"] = std::make_shared<K>(kitchen::VesselKind("plate", 0.044f, 0.069f, 0.019f));
    return m;
  }();
  return shapes.at(kind);
}

// Where each object starts: a patch centre, a half-span per axis and a yaw range.
struct Patch {
  std::string kind;
  Vector2d centre, half;
  double yaw_half;
  Vector3f colour;
};

class GoalTask : public TaskSpec {
 public:
  std::vector<std::string> variations() const override { return {"libero", "wide"}; }
  const kitchen::Layout& layout() const override { return GoalScene(); }
  Scene Sample(Rng& rng) const override {
    // libero: LIBERO-Goal's init regions as its 50 stored init states spread them (about 3 cm per
    // axis, the cream cheese 4), no object turned, fixtures jittered within 2 cm and the arm's
    // joints by 0.02 rad at each reset. wide: wider patches, the cheese turned ±0.6 rad, the
    // kitchen's real-world sizes, fixtures and arm where the layout has them.
    const bool libero = variation() == "libero";
    const double cheese_yaw = libero ? 0 : 0.6, near = libero ? 0.015 : 0.03;
    const std::vector<Patch> patches = {
        {"bowl", {-0.04, -0.02}, Vector2d::Constant(libero ? 0.015 : 0.04), 0, Vector3f(0.08f, 0.08f, 0.09f)},
        {"plate", {-0.1, 0.24}, Vector2d::Constant(near), 0, Vector3f(0.92f, 0.92f, 0.9f)},
        {"cream_cheese",
         {0.12, 0.12},
         Vector2d::Constant(libero ? 0.02 : 0.03),
         cheese_yaw,
         Vector3f(0.95f, 0.95f, 0.85f)},
        {"wine_bottle",
         {0.08, -0.18},
         libero ? Vector2d(0.015, 0.015) : Vector2d(0.02, 0.015),
         0,
         Vector3f(0.1f, 0.3f, 0.12f)}};
    Scene s;
    for (const Patch& p : patches) {
      const double x = p.centre.x() + rng.Uniform(-p.half.x(), p.half.x());
      const double y = p.centre.y() + rng.Uniform(-p.half.y(), p.half.y());
      const double yaw = p.yaw_half > 0 ? rng.Uniform(-p.yaw_half, p.yaw_half) : 0;
      s.objects.push_back(Place(p.kind, x, y, yaw, p.colour));
      if (libero) s.objects.back().shape = LiberoShape(p.kind);
    }
    s.robot_base = Eigen::Translation3d(-0.62, 0, kTable);
    if (libero) {
      for (const char* f : {"cabinet", "stove", "wine_rack"})
        s.fixture_shifts.push_back({f, Vector3f(static_cast<float>(rng.Uniform(-0.01, 0.01)),
                                                static_cast<float>(rng.Uniform(-0.01, 0.01)), 0.0f)});
      robot::Joints q = robot::PandaHome();
      for (int j = 0; j < robot::kArmJoints; ++j) q[j] += rng.Normal(0, 0.02);
      s.robot_start = q;
    }
    return s;
  }
  render::Camera PolicyCamera(const TaskInstance&) const override {
    // agentview: across the table, looking back at the robot and the workspace.
    return render::MakeCamera(kImageSize, kImageSize, 50.0f,
                              render::LookAt(Vector3f(0.85f, 0.0f, 1.55f), Vector3f(-0.12f, 0.0f, 0.92f)));
  }
};

// The cabinet's top face, where this instance's cabinet stands (LIBERO jitters it).
Vector3d CabinetTop(const TaskInstance& env) {
  for (const kitchen::Fixture& f : env.world().layout().fixtures)
    if (f.name == "cabinet") return (f.centre + Vector3f(0, 0, f.half_extents.z())).cast<double>();
  G2P_FAIL("libero_goal: the scene has no cabinet");
}

class BottleOnCabinet : public GoalTask {
 public:
  std::string name() const override { return "bottle_on_cabinet"; }
  std::string target_object() const override { return "wine_bottle"; }
  std::string prompt() const override { return "put the wine bottle on top of the cabinet"; }
  bool Success(const TaskInstance& env) const override {
    return OnSite(env.world(), env.Find("wine_bottle"), CabinetTop(env), kSiteHalf, "cabinet");
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const override {
    PickPlace p;
    p.object = env.Find("wine_bottle");
    const double height = env.world().kind(p.object).height;
    p.grasp_offset = Vector3d(0, 0, height - op.Habit(0.03, 0.055, 0.04));  // the neck
    p.yaw = op.Habit(-1.2, 1.2, 0.0);                                       // the bottle is round: any turn holds it
    p.place = CabinetTop(env) + Vector3d(op.Habit(-0.02, 0.02, 0.0), op.Habit(-0.015, 0.015, 0.0), 0.008);
    p.clearance = 0.08;
    return PickPlacePlan(env, p, op);
  }
};

class CheeseInBowl : public GoalTask {
 public:
  std::string name() const override { return "cheese_in_bowl"; }
  std::string target_object() const override { return "cream_cheese"; }
  std::string prompt() const override { return "put the cream cheese in the bowl"; }
  bool Success(const TaskInstance& env) const override {
    return OnObject(env.world(), env.Find("cream_cheese"), env.Find("bowl"));
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const override {
    PickPlace p;
    p.object = env.Find("cream_cheese");
    const int bowl = env.Find("bowl");
    const Eigen::Isometry3f pose = env.world().Pose(p.object);
    const double yaw = std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));  // seen: the box's turn
    const double height = env.world().kind(p.object).height;
    p.grasp_offset = Vector3d(op.Habit(-0.02, 0.02, 0.0), 0, height * op.Habit(0.45, 0.65, 0.55));
    // Across the short side (either way round), aligned as well as a hand aligns.
    p.yaw = yaw + (op.Habit(false) ? std::numbers::pi : 0) + op.rng().Uniform(-0.12, 0.12);
    p.place = env.world().Pose(bowl).translation().cast<double>() +
              Vector3d(op.Habit(-0.01, 0.01, 0.0), op.Habit(-0.01, 0.01, 0.0),
                       env.world().kind(bowl).height + op.Habit(0.005, 0.02, 0.012));  // dropped in over the rim
    return PickPlacePlan(env, p, op);
  }
};

class BowlOnPlate : public GoalTask {
 public:
  std::string name() const override { return "bowl_on_plate"; }
  std::string target_object() const override { return "bowl"; }
  std::string prompt() const override { return "put the bowl on the plate"; }
  bool Success(const TaskInstance& env) const override {
    return OnObject(env.world(), env.Find("bowl"), env.Find("plate"));
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const override {
    PickPlace p;
    p.object = env.Find("bowl");
    const kitchen::ObjectKind& bowl = env.world().kind(p.object);
    // By the rim, on the side facing the robot: one pad inside the wall, one outside.
    const double around = std::numbers::pi + op.Habit(-1.0, 1.0, 0.0);
    const double rim = bowl.rim_radius - 0.004;
    p.grasp_offset =
        Vector3d(rim * std::cos(around), rim * std::sin(around), bowl.height * op.Habit(0.633, 0.8, 0.717));
    p.yaw = around - std::numbers::pi / 2;
    p.place = env.world().Pose(env.Find("plate")).translation().cast<double>() +
              Vector3d(op.Habit(-0.01, 0.01, 0.0), op.Habit(-0.01, 0.01, 0.0), 0.012);
    return PickPlacePlan(env, p, op);
  }
};

}  // namespace

std::vector<std::unique_ptr<TaskSpec>> LiberoGoalTasks() {
  std::vector<std::unique_ptr<TaskSpec>> t;
  t.push_back(std::make_unique<BottleOnCabinet>());
  t.push_back(std::make_unique<CheeseInBowl>());
  t.push_back(std::make_unique<BowlOnPlate>());
  return t;
}

}  // namespace g2p::tasks
