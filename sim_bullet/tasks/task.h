// The task replicas behind one interface. A TaskSpec is const and shared (scene sampler, goal
// predicate, cameras, scripted plan); a TaskInstance is one rollout's world (Bullet kitchen
// world + the arm), stepped at 20 Hz with LIBERO's 7-D action, observed as LIBERO observes.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/random/rng.h"
#include "sim_bullet/kitchen/liquid.h"
#include "sim_bullet/kitchen/world.h"
#include "sim_bullet/render/renderer.h"
#include "sim_bullet/robot/arm.h"
#include "sim_bullet/tasks/operator.h"

namespace g2p::tasks {

inline constexpr int kImageSize = 128;

struct Scene {
  std::vector<kitchen::ObjectSpec> objects;
  std::vector<std::pair<int, double>> fills;  // (object, ml) of liquid at the start
  Eigen::Isometry3d robot_base = Eigen::Isometry3d::Identity();
  std::optional<robot::Joints> robot_start;  // the arm's first joints; unset: robot::PandaHome()
  // Fixtures moved from where the task's layout has them, by name: LIBERO jitters its fixtures at
  // each reset.
  std::vector<std::pair<std::string, Eigen::Vector3f>> fixture_shifts;
};

// A scripted demonstrator's waypoint: a TCP pose to reach with the gripper held open or closed.
struct Waypoint {
  Eigen::Isometry3d tcp;
  double gripper = -1;      // −1 open, +1 closed while moving to it
  double tolerance = 0.01;  // m: reached when this close (and 0.1 rad)
  int settle_steps = 0;     // steps to wait once reached (the gripper closing, say)
};

class TaskInstance;

// Which scene profile a task samples and which demonstrator plans its demos: part of the identity
// of every demos file and evaluation made with it.
struct TaskSetting {
  std::string variation;                      // a name of the task's variations(); "": its default
  std::string operator_style = "consistent";  // operator.h: consistent | diverse
};

class TaskSpec {
 public:
  virtual ~TaskSpec() = default;
  // The scene profiles this task samples, its default first (docs/tasks.md): the LIBERO-Goal
  // replicas' "libero" (LIBERO's object sizes, spans and fixed yaws) and "wide" (real-world
  // sizes, wider spans, the cream cheese turned); the primitives' "lab" (the project's spans) and
  // "lab_narrow" (those scenes with LIBERO-Goal's ±1.5 cm spans).
  virtual std::vector<std::string> variations() const = 0;
  std::string variation() const { return variation_.empty() ? variations().front() : variation_; }
  OperatorStyle operator_style() const { return operator_style_; }
  // "variation=…\noperator=…\ndemonstrator=N", for the identity of what was made with this spec.
  std::string SettingKey() const;
  virtual std::string name() const = 0;
  virtual std::string prompt() const = 0;  // the language instruction
  virtual int horizon() const { return 300; }
  virtual const kitchen::Layout& layout() const = 0;
  virtual Scene Sample(Rng& rng) const = 0;  // randomised initial placements, of variation()
  virtual bool Success(const TaskInstance& env) const = 0;
  // The object kind the task moves (the one its scripted plan grasps first): rollouts are told
  // apart by whether the gripper ever held it (tasks/rollout.h's outcomes).
  virtual std::string target_object() const = 0;
  // The policy camera ("agentview", or "head" for the real-robot replicas) and the wrist camera.
  virtual std::string policy_camera() const { return "agentview"; }
  virtual render::Camera PolicyCamera(const TaskInstance& env) const = 0;
  // A plan from the current state: what the scene shows decides it, the operator's habits make
  // the free choices (approach yaw on a round object, heights, offsets).
  virtual std::vector<Waypoint> Plan(const TaskInstance& env, Operator& op) const = 0;

 private:
  friend const TaskSpec& FindTask(const std::string& name, const TaskSetting& setting);
  std::string variation_;  // set by FindTask when it makes the spec, before it is shared
  OperatorStyle operator_style_ = OperatorStyle::kConsistent;
};

// registry.cc: the two families below, in order, at their default settings; AllTasks makes a new
// instance of each.
const std::vector<std::unique_ptr<TaskSpec>>& Tasks();
std::vector<std::unique_ptr<TaskSpec>> AllTasks();
std::vector<std::unique_ptr<TaskSpec>> LiberoGoalTasks();  // libero_goal.cc
std::vector<std::unique_ptr<TaskSpec>> PrimitiveTasks();   // primitives.cc
const TaskSpec& FindTask(const std::string& name);         // throws UnknownName, listing the tasks
// The task under a setting, made once per setting and kept; an unknown variation or operator
// throws, naming the task and listing the choices.
const TaskSpec& FindTask(const std::string& name, const TaskSetting& setting);
std::vector<std::string> TaskNames();  // in registry order

struct Observation {
  std::vector<uint8_t> agentview_rgb, eye_in_hand_rgb;  // 128×128×3 each (empty when not rendered)
  std::array<double, 3> ee_pos{}, ee_ori{};             // ee_ori: axis-angle
  std::array<double, 2> gripper_states{};               // finger positions, ±width/2
  robot::Joints joint_states;
  // Diagnostics only, empty unless asked for: the simulator's state (robomimic's `states`:
  // joints, width, object poses, volumes), for the privileged low-dimensional baseline that
  // separates perception from behaviour cloning. A real robot has no such observation.
  std::vector<double> privileged_state;
};

class TaskInstance {
 public:
  TaskInstance(const TaskSpec& spec, uint64_t seed);
  TaskInstance(const TaskInstance&) = delete;  // the world refers to layout_: it stays where it was made
  TaskInstance& operator=(const TaskInstance&) = delete;
  // One 20 Hz control step (6 physics steps at 120 Hz, liquids with them); returns whether the
  // goal holds now.
  bool Step(const robot::Action& action);
  Observation Observe(bool images = true, bool privileged_state = false);
  std::vector<double> State() const;  // joints, width, object poses, container volumes: robomimic's `states`
  std::array<double, 7> ObjectPose(int i) const;  // object i's pose as State() holds it: x, y, z, w, x, y, z

  const TaskSpec& spec() const { return spec_; }
  uint64_t seed() const { return seed_; }
  int steps() const { return steps_; }
  bool success() const { return success_; }
  const kitchen::KitchenWorld& world() const { return *world_; }
  const kitchen::Liquids& liquids() const { return *liquids_; }
  const robot::PandaArm& arm() const { return *arm_; }
  int Find(const std::string& kind) const { return world_->Find(kind); }
  render::Camera HandCamera() const;
  std::vector<render::Instance> Instances() const;  // scene + robot, for rendering
  void Render(const render::Camera& camera, render::Frame& frame);
  // Evaluation truth, never an observation: for each object of the world, the mean of its pixels
  // in the policy camera's id mask of the last Observe with images, as u, v ∈ [0, 1] of the
  // image, and its pixel count (0: out of view or hidden; u = v = 0). Objects × 3, empty before
  // the first such Observe.
  std::vector<float> ObjectCentroids() const;

 private:
  const TaskSpec& spec_;
  uint64_t seed_;
  Scene scene_;
  kitchen::Layout layout_;  // the spec's, with the scene's fixture shifts
  std::unique_ptr<kitchen::KitchenWorld> world_;
  std::unique_ptr<robot::PandaArm> arm_;
  std::unique_ptr<kitchen::Liquids> liquids_;
  render::Rasterizer raster_;
  render::Frame policy_frame_;  // the last Observe's policy camera (ObjectCentroids reads its mask)
  int steps_ = 0;
  bool success_ = false;
};

}  // namespace g2p::tasks
