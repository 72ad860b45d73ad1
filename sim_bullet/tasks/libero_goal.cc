// The LIBERO-Goal replicas: one scene (table, wooden cabinet, flat stove, wine rack; black bowl,
// plate, cream cheese, wine bottle) and three goals with LIBERO's On predicate (docs/formats.md).
#include <Eigen/Dense>
#include <numbers>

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

class GoalTask : public TaskSpec {
 public:
  const kitchen::Layout& layout() const override { return GoalScene(); }
  Scene Sample(Rng& rng) const override {
    // Each object in its own patch, shifted and turned per seed (LIBERO's init regions).
    Scene s;
    s.objects = {Place("bowl", -0.04 + rng.Uniform(-0.04, 0.04), -0.02 + rng.Uniform(-0.04, 0.04), 0,
                       Vector3f(0.08f, 0.08f, 0.09f)),
                 Place("plate", -0.1 + rng.Uniform(-0.03, 0.03), 0.24 + rng.Uniform(-0.03, 0.03), 0,
                       Vector3f(0.92f, 0.92f, 0.9f)),
                 Place("cream_cheese", 0.12 + rng.Uniform(-0.03, 0.03), 0.12 + rng.Uniform(-0.03, 0.03),
                       rng.Uniform(-0.6, 0.6), Vector3f(0.95f, 0.95f, 0.85f)),
                 Place("wine_bottle", 0.08 + rng.Uniform(-0.02, 0.02), -0.18 + rng.Uniform(-0.015, 0.015), 0,
                       Vector3f(0.1f, 0.3f, 0.12f))};
    s.robot_base = Eigen::Translation3d(-0.62, 0, kTable);
    return s;
  }
  render::Camera PolicyCamera(const TaskInstance&) const override {
    // agentview: across the table, looking back at the robot and the workspace.
    return render::MakeCamera(kImageSize, kImageSize, 50.0f,
                              render::LookAt(Vector3f(0.85f, 0.0f, 1.55f), Vector3f(-0.12f, 0.0f, 0.92f)));
  }
};

class BottleOnCabinet : public GoalTask {
 public:
  std::string name() const override { return "bottle_on_cabinet"; }
  std::string target_object() const override { return "wine_bottle"; }
  std::string prompt() const override { return "put the wine bottle on top of the cabinet"; }
  bool Success(const TaskInstance& env) const override {
    return OnSite(env.world(), env.Find("wine_bottle"), SiteTop(), kSiteHalf, "cabinet");
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Rng& rng) const override {
    PickPlace p;
    p.object = env.Find("wine_bottle");
    p.grasp_offset = Vector3d(0, 0, rng.Uniform(0.245, 0.27));  // the neck
    p.yaw = rng.Uniform(-1.2, 1.2);
    p.place = SiteTop() + Vector3d(rng.Uniform(-0.02, 0.02), rng.Uniform(-0.015, 0.015), 0.008);
    p.clearance = 0.08;
    return PickPlacePlan(env, p, rng);
  }

 private:
  static Vector3d SiteTop() { return (kCabinetCentre + Vector3f(0, 0, kCabinetHalf.z())).cast<double>(); }
};

class CheeseInBowl : public GoalTask {
 public:
  std::string name() const override { return "cheese_in_bowl"; }
  std::string target_object() const override { return "cream_cheese"; }
  std::string prompt() const override { return "put the cream cheese in the bowl"; }
  bool Success(const TaskInstance& env) const override {
    return OnObject(env.world(), env.Find("cream_cheese"), env.Find("bowl"));
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Rng& rng) const override {
    PickPlace p;
    p.object = env.Find("cream_cheese");
    const Eigen::Isometry3f pose = env.world().Pose(p.object);
    const double yaw = std::atan2(pose.linear()(1, 0), pose.linear()(0, 0));
    p.grasp_offset = Vector3d(rng.Uniform(-0.02, 0.02), 0, rng.Uniform(0.018, 0.026));
    p.yaw = yaw + (rng.Bernoulli(0.5) ? 0 : std::numbers::pi) + rng.Uniform(-0.12, 0.12);  // across the short side
    p.place = env.world().Pose(env.Find("bowl")).translation().cast<double>() +
              Vector3d(rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01),
                       rng.Uniform(0.065, 0.08));  // dropped in from over the rim
    return PickPlacePlan(env, p, rng);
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
  std::vector<Waypoint> Plan(const TaskInstance& env, Rng& rng) const override {
    PickPlace p;
    p.object = env.Find("bowl");
    // By the rim, somewhere on the side facing the robot: one pad inside the wall, one outside.
    const double around = std::numbers::pi + rng.Uniform(-1.0, 1.0);
    const double rim = env.world().kind(p.object).rim_radius - 0.004;
    p.grasp_offset = Vector3d(rim * std::cos(around), rim * std::sin(around), rng.Uniform(0.038, 0.048));
    p.yaw = around - std::numbers::pi / 2;
    p.place = env.world().Pose(env.Find("plate")).translation().cast<double>() +
              Vector3d(rng.Uniform(-0.01, 0.01), rng.Uniform(-0.01, 0.01), 0.012);
    return PickPlacePlan(env, p, rng);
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
