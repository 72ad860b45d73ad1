// The task replicas behind one interface. A TaskSpec is const and shared (scene sampler, goal
// predicate, cameras, scripted plan); a TaskInstance is one rollout's world (Bullet kitchen
// world + the arm), stepped at 20 Hz with LIBERO's 7-D action, observed as LIBERO observes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/random/rng.h"
#include "sim_bullet/kitchen/liquid.h"
#include "sim_bullet/kitchen/world.h"
#include "sim_bullet/render/renderer.h"
#include "sim_bullet/robot/arm.h"

namespace g2p::tasks {

inline constexpr int kImageSize = 128;

struct Scene {
  std::vector<kitchen::ObjectSpec> objects;
  std::vector<std::pair<int, double>> fills;  // (object, ml) of liquid at the start
  Eigen::Isometry3d robot_base = Eigen::Isometry3d::Identity();
};

// A scripted demonstrator's waypoint: a TCP pose to reach with the gripper held open or closed.
struct Waypoint {
  Eigen::Isometry3d tcp;
  double gripper = -1;      // −1 open, +1 closed while moving to it
  double tolerance = 0.01;  // m: reached when this close (and 0.1 rad)
  int settle_steps = 0;     // steps to wait once reached (the gripper closing, say)
};

class TaskInstance;

class TaskSpec {
 public:
  virtual ~TaskSpec() = default;
  virtual std::string name() const = 0;
  virtual std::string prompt() const = 0;  // the language instruction
  virtual int horizon() const { return 300; }
  virtual const kitchen::Layout& layout() const = 0;
  virtual Scene Sample(Rng& rng) const = 0;  // randomised initial placements
  virtual bool Success(const TaskInstance& env) const = 0;
  // The object kind the task moves (the one its scripted plan grasps first): rollouts are told
  // apart by whether the gripper ever held it (tasks/rollout.h's outcomes).
  virtual std::string target_object() const = 0;
  // The policy camera ("agentview", or "head" for the real-robot replicas) and the wrist camera.
  virtual std::string policy_camera() const { return "agentview"; }
  virtual render::Camera PolicyCamera(const TaskInstance& env) const = 0;
  // A plan from the current state; varied by rng (approach yaw, heights, offsets).
  virtual std::vector<Waypoint> Plan(const TaskInstance& env, Rng& rng) const = 0;
};

const std::vector<std::unique_ptr<TaskSpec>>& Tasks();     // registry.cc: the two families below, in order
std::vector<std::unique_ptr<TaskSpec>> LiberoGoalTasks();  // libero_goal.cc
std::vector<std::unique_ptr<TaskSpec>> PrimitiveTasks();   // primitives.cc
const TaskSpec& FindTask(const std::string& name);         // throws UnknownName, listing the tasks
std::vector<std::string> TaskNames();                      // in registry order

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
  // One 20 Hz control step (6 physics steps at 120 Hz, liquids with them); returns whether the
  // goal holds now.
  bool Step(const robot::Action& action);
  Observation Observe(bool images = true, bool privileged_state = false);
  std::vector<double> State() const;  // joints, width, object poses, container volumes: robomimic's `states`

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
  std::unique_ptr<kitchen::KitchenWorld> world_;
  std::unique_ptr<robot::PandaArm> arm_;
  std::unique_ptr<kitchen::Liquids> liquids_;
  render::Rasterizer raster_;
  render::Frame policy_frame_;  // the last Observe's policy camera (ObjectCentroids reads its mask)
  int steps_ = 0;
  bool success_ = false;
};

}  // namespace g2p::tasks
