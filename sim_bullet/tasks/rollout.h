// One rollout of a policy in a task: up to the task's horizon, stopping at success, optionally
// recording everything a robomimic demo holds (observations with images, actions, rewards,
// states) and the target-domain affordance truth at each grasp.
#pragma once

#include <functional>
#include <optional>

#include "core/data/analysis/first_close.h"
#include "core/data/io/demos.h"
#include "sim_bullet/tasks/policy.h"

namespace g2p::tasks {

// What a rollout did with the task's target object (TaskSpec::target_object), which tells
// failures apart: never held anything (the reach or the grasp failed), held another object (the
// wrong one was chosen), held the target and did not finish (placement, pouring, a drop), or
// success.
enum class Outcome { kSuccess, kHeldTarget, kHeldOther, kNoGrasp };
inline constexpr Outcome kOutcomes[] = {Outcome::kSuccess, Outcome::kHeldTarget, Outcome::kHeldOther,
                                        Outcome::kNoGrasp};
const char* OutcomeName(Outcome o);  // "success", "held_target", "held_other", "no_grasp"

struct RolloutResult {
  bool success = false;
  int steps = 0;             // control steps taken (to success, or the horizon)
  bool held_target = false;  // the gripper held the task's target object after some step
  bool held_other = false;   // … or another object
  int releases = 0;          // times the gripper let go of what it held (held_target with 0: held to the end)
  // The hand and the target object at the first close command (none: it never closed, or the
  // task has no target object); what a demo recording of the rollout gives FirstClose.
  std::optional<analysis::CloseEvent> first_close;
  Outcome outcome() const;   // in that order of precedence
};

struct RolloutOptions {
  bool record = false;  // fill `demo`
  int horizon = 0;      // 0: the task's
  // Steps to keep acting (and recording) once the task succeeds; the result stays a success only
  // if the task still holds at the end. Demonstrations use it: an operator's recording goes on
  // through the release and the retreat, and a demo cut at the success step holds the release
  // in a single step, which a cloned policy never learns to take.
  int after_success = 0;
  // Called with the policy camera's 128×128 RGB after every step (for videos); may be empty.
  std::function<void(const std::vector<uint8_t>& rgb, const TaskInstance&)> on_frame;
};

RolloutResult Rollout(TaskInstance& env, Policy& policy, const RolloutOptions& options, Demo* demo = nullptr);

// One rollout advanced a step at a time by whoever holds the policy, so that several rollouts can
// step in lockstep and their policies act together (one batched model call for all worlds).
// Rollout() is this loop with one policy: `while (!r.done()) r.Step(policy.Act(r.observation()));`.
class RolloutRun {
 public:
  // images / privileged: what each observation holds (a policy's needs_images and
  // needs_privileged_state). The env and the demo must outlive the run.
  RolloutRun(TaskInstance& env, bool images, bool privileged, const RolloutOptions& options, Demo* demo = nullptr);
  bool done() const { return t_ >= horizon_ || after_ >= options_.after_success; }
  const Observation& observation() const { return obs_; }  // what the next action is chosen on
  void Step(const robot::Action& a);
  // The result so far; once done, the final one (and the demo's closing fields are filled).
  RolloutResult result() const { return r_; }

 private:
  void Close();
  TaskInstance& env_;
  const bool images_, privileged_;
  const RolloutOptions options_;
  Demo* demo_;
  int horizon_;
  int target_;              // the target object's index in the world
  analysis::CloseEvent start_;  // the hand's orientation and the target's pose at step 0
  int t_ = 0, after_ = -1;  // after_: steps taken since the first success
  Observation obs_;
  RolloutResult r_;
};

// The projection of a world point in a camera: pixels, and whether it is in front and in view.
bool ProjectToImage(const render::Camera& camera, const Eigen::Vector3d& p, std::array<float, 2>* uv);

}  // namespace g2p::tasks
