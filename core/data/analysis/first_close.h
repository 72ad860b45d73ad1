// Where the hand was when the gripper was first commanded closed, against where the task's object
// stood: the analysis that tells a policy which reads the scene (it closes where the object is)
// from one that replays the demos' average path (it closes at one place whatever the scene).
//
// One event per rollout or demo, taken live by a rollout (tasks/rollout.h) or from a stored
// demo's arrays (FirstClose below: the same numbers); one description and one summary for both,
// which the eval stage, `g2p report` and `g2p analyze --first-close` print.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/data/io/demos.h"
#include "core/random/bootstrap.h"

namespace g2p::analysis {

// A pose as the simulator's `states` hold it: x, y, z (m), quaternion w, x, y, z.
using Pose7 = std::array<double, 7>;

struct CloseEvent {
  int step = 0;                                        // the first step whose gripper action is > 0 (close)
  int object_index = 0;                                // the object's index among the world's (its place in `states`)
  std::array<double, 3> hand{};                        // ee_pos of the observation that action was chosen on
  std::array<double, 3> hand_ori_start{}, hand_ori{};  // ee_ori (axis-angle) at step 0 and then
  Pose7 object_start{}, object{};                      // the object's pose at step 0 and then
};

// The event from a stored demo: its first close command, its ee_pos / ee_ori, and object
// `object`'s pose in `states` (the arm's joints, the gripper width, then 7 numbers per object).
// nullopt when the demo never closes; fails naming `where` when the arrays cannot hold the object.
std::optional<CloseEvent> FirstClose(const Demo& d, int object, const std::string& where);

// Object `object`'s pose at step t of a stored demo's `states`; fails naming `where` when the
// states cannot hold it.
Pose7 ObjectPoseAt(const Demo& d, int64_t t, int object, const std::string& where);

// The object most demos hold nearest to the hand at their first close (0 when none closes), for
// files that do not say which object their task is about.
int NearestObjectAtClose(const std::vector<Demo>& demos, const std::string& where);

// The rotation convention every analysis of demos uses, once: a parallel gripper closes along the
// hand's y axis, and an object's yaw is the angle of its own y axis about the vertical.
double ObjectYaw(const Pose7& p);  // degrees from the world's x axis, (−180, 180]
// The signed turn (degrees) about the vertical from the hand's closing axis at orientation a to
// that at b (ee_ori, axis-angle).
double HandTurn(const std::array<double, 3>& a, const std::array<double, 3>& b);

// An event in the terms a reader checks: degrees about the vertical, folded into [−90, 90) where a
// parallel gripper cannot tell a half turn apart.
struct CloseRow {
  int step = 0;
  std::array<double, 3> offset_mm{};  // hand − object at the close, world axes
  double yaw_to_object = 0;           // the hand's closing axis against the object's y axis, folded
  double turned = 0;                  // how far the closing axis turned since step 0 (signed)
  double asked = 0;                   // the turn the object's yaw asked for at step 0, folded
};
CloseRow Describe(const CloseEvent& e);

// How one quantity follows another over the closes: the least-squares slope, Pearson's r with
// its 95 % bootstrap interval, and the standard deviation of (follower − leader). Undefined
// (nullopt) below 3 closes or where either side does not vary.
struct Follow {
  std::optional<double> slope, r;
  Percentiles r_interval;
  double residual = 0;
};

struct CloseSummary {
  int rollouts = 0, closed = 0;
  std::array<Follow, 2>
      position;  // per horizontal axis: the hand at the close on the object at step 0 (residual in mm)
  Follow turn;   // the hand's turn on the turn the object's yaw asked for (degrees)
};
CloseSummary Summarise(const std::vector<std::optional<CloseEvent>>& events);

// "+1.00 (r +0.98 [+0.95, +1.00])"; "+0.00 (r –)" for a follower that does not vary; "–" where
// the leader does not vary or fewer than 3 closed.
std::string FollowText(const Follow& f);
// "26.5 / 29.2": the residuals of x and y in mm, or "–" below 3 closes.
std::string ResidualText(const CloseSummary& s);
// "45/50 closed; x +0.00 (r …); y …; residual x / y 26.5 / 29.2 mm; turn –": one line for a terminal.
std::string SummaryText(const CloseSummary& s);
nlohmann::json ToJson(const CloseSummary& s);

nlohmann::json ToJson(const CloseEvent& e);
// Fails naming `where` and the field when `j` is not an event ToJson wrote.
CloseEvent CloseEventFromJson(const nlohmann::json& j, const std::string& where);

}  // namespace g2p::analysis
