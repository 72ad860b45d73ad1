// The real-robot replicas: the paper's three primitives on a humanoid-style setup (an
// egocentric head camera above and behind the arm, the same parallel gripper): pick_place
// (the tomato onto the plate), pour (from a cup into a bowl, judged by the volume received, the
// kitchen replica's abstraction) and tool_use (a ladle from a pot into a bowl).
#include <Eigen/Dense>
#include <functional>
#include <numbers>

#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/pick_place_plan.h"
#include "sim_bullet/tasks/predicates.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector3f;

constexpr float kTop = 0.9f;
constexpr double kPi = std::numbers::pi;

const kitchen::Layout& CounterScene() {
  static const kitchen::Layout l = [] {
    kitchen::Layout s;
    s.name = "robot_counter";
    s.fixtures = {{"floor", Vector3f(0, 0, -0.02f), Vector3f(2.0f, 2.0f, 0.02f), Vector3f(0.45f, 0.4f, 0.35f)},
                  {"counter", Vector3f(0, 0, kTop / 2), Vector3f(0.4f, 0.6f, kTop / 2), Vector3f(0.75f, 0.74f, 0.7f)},
                  {"backsplash", Vector3f(0.43f, 0, 1.2f), Vector3f(0.02f, 0.6f, 0.3f), Vector3f(0.86f, 0.84f, 0.78f)}};
    return s;
  }();
  return l;
}

kitchen::ObjectSpec Put(const std::string& kind, double x, double y, double yaw, float scale = 1.0f) {
  kitchen::ObjectSpec s;
  s.kind = kind;
  s.scale = scale;
  s.colour = kitchen::FindKind(kind).colour;
  s.pose = Eigen::Translation3f(static_cast<float>(x), static_cast<float>(y), kTop + 0.002f) *
           Eigen::AngleAxisf(static_cast<float>(yaw), Vector3f::UnitZ());
  return s;
}

double YawFor(const Vector3d& closing) {  // TopDown(yaw)'s closing direction (−sin, cos) = closing
  return std::atan2(-closing.x(), closing.y());
}

class PrimitiveTask : public TaskSpec {
 public:
  // lab: the project's own spans for the real-robot setups (the paper says "random initial
  // placements" and no more; its primitives have no LIBERO counterpart). lab_narrow: the same
  // scenes with every position span at most LIBERO-Goal's ±1.5 cm, the same draws in the same order.
  std::vector<std::string> variations() const override { return {"lab", "lab_narrow"}; }
  const kitchen::Layout& layout() const override { return CounterScene(); }
  std::string policy_camera() const override { return "head"; }
  render::Camera PolicyCamera(const TaskInstance& env) const override {
    // The head: the arm is the humanoid's right arm, so the eyes are 22 cm to its left, 30 cm
    // behind and 70 cm above its base, looking down at the workspace.
    const Vector3f base = env.arm().base().translation().cast<float>();
    return render::MakeCamera(
        kImageSize, kImageSize, 65.0f,
        render::LookAt(base + Vector3f(-0.3f, 0.22f, 0.7f), base + Vector3f(0.7f, 0.02f, -0.05f)));
  }

 protected:
  // A uniform offset in [−h, h], h the lab profile's half-span or, under lab_narrow, at most 1.5 cm.
  double Offset(Rng& rng, double lab_half) const {
    const double h = variation() == "lab_narrow" ? std::min(lab_half, 0.015) : lab_half;
    return rng.Uniform(-h, h);
  }
};

class PickPlaceTask : public PrimitiveTask {
 public:
  std::string name() const override { return "pick_place"; }
  std::string target_object() const override { return "tomato"; }
  std::string prompt() const override { return "pick up the tomato and put it on the plate"; }
  Scene Sample(Rng& rng) const override {
    Scene s;
    s.objects = {Put("tomato", 0.0 + Offset(rng, 0.05), -0.14 + Offset(rng, 0.05), 0),
                 Put("plate", 0.02 + Offset(rng, 0.04), 0.15 + Offset(rng, 0.04), 0),
                 Put("cup", 0.2 + Offset(rng, 0.03), 0.0 + Offset(rng, 0.05), 0)};  // a distractor
    s.robot_base = Eigen::Translation3d(-0.55, 0, kTop);
    return s;
  }
  bool Success(const TaskInstance& env) const override {
    return OnObject(env.world(), env.Find("tomato"), env.Find("plate"));
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const override {
    PickPlace p;
    p.object = env.Find("tomato");
    p.grasp_offset = Vector3d(0, 0, op.Habit(0.03, 0.04, 0.035));
    p.yaw = op.Habit(0.0, kPi, kPi / 2);  // the tomato is round: any turn holds it
    p.place = env.world().Pose(env.Find("plate")).translation().cast<double>() +
              Vector3d(op.Habit(-0.012, 0.012, 0.0), op.Habit(-0.012, 0.012, 0.0), 0.015);
    return PickPlacePlan(env, p, op);
  }
};

// Tilt in stages about a horizontal axis, the TCP at tcp_at(angle) for each, hold at the end,
// then back upright a little higher.
void AppendTilt(std::vector<Waypoint>& plan, const std::function<Vector3d(double)>& tcp_at, const Matrix3d& upright,
                const Vector3d& axis, double max_tilt, int hold) {
  for (const double f : {0.4, 0.75, 1.0}) {
    const Matrix3d r = Eigen::AngleAxisd(f * max_tilt, axis).toRotationMatrix() * upright;
    plan.push_back(WaypointAt(tcp_at(f * max_tilt), r, 1, 0.015, f == 1.0 ? hold : 0));
  }
  plan.push_back(WaypointAt(tcp_at(0) + Vector3d(0, 0, 0.05), upright, 1, 0.02));
}

// Judged by the liquid the bowl has received, the kitchen replica's volume abstraction.
class ServeTask : public PrimitiveTask {
 public:
  virtual double target_ml() const = 0;
  bool Success(const TaskInstance& env) const override {
    return env.liquids().volume_ml(env.Find("bowl")) >= target_ml();
  }
};

class PourTask : public ServeTask {
 public:
  double target_ml() const override { return 80; }
  std::string name() const override { return "pour"; }
  std::string target_object() const override { return "cup"; }
  std::string prompt() const override { return "pour the water from the cup into the bowl"; }
  Scene Sample(Rng& rng) const override {
    Scene s;
    s.objects = {Put("cup", 0.0 + Offset(rng, 0.04), -0.14 + Offset(rng, 0.04), 0, 0.85f),
                 Put("bowl", 0.04 + Offset(rng, 0.04), 0.13 + Offset(rng, 0.04), 0)};
    s.fills = {{0, rng.Uniform(140, 170)}};
    s.robot_base = Eigen::Translation3d(-0.55, 0, kTop);
    return s;
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const override {
    const kitchen::KitchenWorld& w = env.world();
    const int cup = env.Find("cup"), bowl = env.Find("bowl");
    const Vector3d c = w.Pose(cup).translation().cast<double>(), b = w.Pose(bowl).translation().cast<double>();
    const double r = w.kind(cup).rim_radius * w.spec(cup).scale, h = w.kind(cup).height * w.spec(cup).scale;
    Vector3d dir = b - c;
    dir.z() = 0;
    dir.normalize();
    // Hold the rim on the side away from the bowl, pads across the wall, so the lip facing the
    // bowl becomes the spout.
    const Vector3d grip_local = -dir * (r - 0.004) + Vector3d(0, 0, h - 0.02);
    const Matrix3d upright = TopDown(YawFor(dir));
    const Vector3d grasp = c + grip_local;
    // Where the TCP must be for the spout (the near lip) to sit over the bowl at full tilt.
    const double tilt = op.Habit(1.75, 2.0, 1.875);
    const Vector3d axis = Vector3d::UnitZ().cross(dir).normalized();
    const double bowl_top = b.z() + w.kind(bowl).height;
    const Vector3d spout_goal = b + Vector3d(op.Habit(-0.015, 0.015, 0.0), op.Habit(-0.015, 0.015, 0.0), 0) +
                                Vector3d(0, 0, bowl_top - b.z() + op.Habit(0.065, 0.085, 0.075));
    // Liquids' spout is the cup's base + its axis·h + the horizontal lean·r (kitchen/liquid.cc):
    // at each tilt, put the TCP where that point is over the bowl, so the stream never misses.
    const auto pour_tcp = [=](double angle) -> Vector3d {
      const Matrix3d tilted = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      return spout_goal - tilted * (Vector3d(0, 0, h) - grip_local) - dir * r;
    };
    const Vector3d pour_at = pour_tcp(0);
    const double carry = std::max(grasp.z(), pour_at.z()) + op.Habit(0.1, 0.15, 0.125);
    std::vector<Waypoint> plan = ApproachAndGrasp(env, grasp, upright, op.Habit(0.1, 0.15, 0.125), carry);
    plan.push_back(WaypointAt(Vector3d(pour_at.x(), pour_at.y(), carry), upright, 1, 0.02));
    // No straight descent beside the bowl: upright and low, the cup would sweep the bowl away.
    AppendTilt(plan, pour_tcp, upright, axis, tilt, static_cast<int>(op.Habit(int64_t{25}, 40, 32)));
    plan.push_back(WaypointAt(grasp + Vector3d(0, 0, 0.1), upright, 1, 0.03));
    plan.push_back(WaypointAt(grasp + Vector3d(0, 0, 0.005), upright, 1, 0.01));
    plan.push_back(WaypointAt(grasp + Vector3d(0, 0, 0.005), upright, -1, 0.02, 6));
    plan.push_back(WaypointAt(grasp + Vector3d(0, 0, 0.1), upright, -1, 0.03));
    return plan;
  }
};

class ToolUseTask : public ServeTask {
 public:
  double target_ml() const override { return 20; }  // a third of a ladle: some always drips on the way
  std::string name() const override { return "tool_use"; }
  std::string target_object() const override { return "ladle"; }
  std::string prompt() const override { return "use the ladle to serve soup from the pot into the bowl"; }
  int horizon() const override { return 400; }
  Scene Sample(Rng& rng) const override {
    Scene s;
    // The ladle lies with its handle toward the robot, the pot to the right, the bowl to the left:
    // with its head in the pot or over the bowl, the 20-cm-wide hand stays clear of the pot's rim.
    s.objects = {Put("ladle", 0.1 + Offset(rng, 0.02), 0.09 + Offset(rng, 0.02), rng.Uniform(-0.15, 0.15)),
                 Put("pot", 0.23 + Offset(rng, 0.02), -0.11 + Offset(rng, 0.02), 0),
                 Put("bowl", 0.22 + Offset(rng, 0.02), 0.21 + Offset(rng, 0.02), 0)};
    s.fills = {{1, rng.Uniform(1200, 1600)}};
    s.robot_base = Eigen::Translation3d(-0.55, 0, kTop);
    return s;
  }
  std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const override {
    const kitchen::KitchenWorld& w = env.world();
    const int ladle = env.Find("ladle"), pot = env.Find("pot"), bowl = env.Find("bowl");
    const Isometry3d lp = w.Pose(ladle).cast<double>();
    const Vector3d along = lp.linear().col(0), across = lp.linear().col(1);
    // Pads across the handle, 15 cm from the head; the head's opening 18 cm further along.
    const Vector3d grasp = lp * Vector3d(-0.15, 0, 0.0) + Vector3d(0, 0, 0.022);
    const Matrix3d upright = TopDown(YawFor(across));
    const Vector3d head_from_tcp = lp * Vector3d(0.03, 0, 0) - grasp;  // kept while held (no turn)
    const Vector3d p = w.Pose(pot).translation().cast<double>(), b = w.Pose(bowl).translation().cast<double>();
    const double pot_h = w.kind(pot).height, surface = p.z() + env.liquids().fill(pot) * pot_h;
    const double carry = p.z() + pot_h + 0.12 + op.Habit(0.0, 0.04, 0.02);
    const Vector3d dip = Vector3d(p.x(), p.y(), surface - op.Habit(0.02, 0.03, 0.025)) - head_from_tcp;
    const Vector3d serve =
        Vector3d(b.x(), b.y(), b.z() + w.kind(bowl).height + op.Habit(0.03, 0.05, 0.04)) - head_from_tcp;
    std::vector<Waypoint> plan = ApproachAndGrasp(env, grasp, upright, op.Habit(0.08, 0.12, 0.1), carry);
    for (const Waypoint& x :
         {WaypointAt(Vector3d(dip.x(), dip.y(), carry), upright, 1, 0.02),
          WaypointAt(dip, upright, 1, 0.01, static_cast<int>(op.Habit(int64_t{6}, 12, 9))),  // scoop
          WaypointAt(Vector3d(dip.x(), dip.y(), carry), upright, 1, 0.02),
          WaypointAt(Vector3d(serve.x(), serve.y(), carry), upright, 1, 0.02), WaypointAt(serve, upright, 1, 0.012)})
      plan.push_back(x);
    // Roll the head over about the handle so it empties into the bowl.
    AppendTilt(
        plan, [serve](double) { return serve; }, upright, along, op.Habit(1.6, 1.9, 1.75),
        static_cast<int>(op.Habit(int64_t{10}, 20, 15)));
    return plan;
  }
};

}  // namespace

std::vector<std::unique_ptr<TaskSpec>> PrimitiveTasks() {
  std::vector<std::unique_ptr<TaskSpec>> t;
  t.push_back(std::make_unique<PickPlaceTask>());
  t.push_back(std::make_unique<PourTask>());
  t.push_back(std::make_unique<ToolUseTask>());
  return t;
}

}  // namespace g2p::tasks
