#include "core/data/analysis/first_close.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/util/check.h"

namespace g2p::analysis {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The y axis of a rotation: a parallel gripper's closing direction (the fingers move along the
// hand's y), and the axis an object's yaw is read from.
Eigen::Vector3d YAxisOfAxisAngle(const std::array<double, 3>& w) {
  const Eigen::Vector3d v(w[0], w[1], w[2]);
  const double angle = v.norm();
  if (angle < 1e-12) return Eigen::Vector3d::UnitY();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix().col(1);
}

Eigen::Vector3d YAxisOfPose(const Pose7& p) {
  return Eigen::Quaterniond(p[3], p[4], p[5], p[6]).normalized().toRotationMatrix().col(1);
}

// The signed angle (degrees) from a to b, both projected on the horizontal plane.
double YawBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y()) * 180.0 / kPi;
}

double Folded(double degrees) {  // into [−90, 90)
  const double f = std::fmod(degrees + 90.0, 180.0);
  return (f < 0 ? f + 180.0 : f) - 90.0;
}

Follow FollowOf(const std::vector<double>& leader, const std::vector<double>& follower, double residual_scale) {
  Follow f;
  if (leader.size() < 3) return f;
  f.slope = Slope(leader, follower);
  f.r = Correlation(leader, follower);
  if (f.r)
    f.r_interval = BootstrapPercentiles(static_cast<int64_t>(leader.size()), [&](const std::vector<int64_t>& rows) {
      return Correlation(leader, follower, &rows);
    });
  double mean = 0, sq = 0;
  for (size_t i = 0; i < leader.size(); ++i) mean += follower[i] - leader[i];
  mean /= leader.size();
  for (size_t i = 0; i < leader.size(); ++i) sq += std::pow(follower[i] - leader[i] - mean, 2);
  f.residual = residual_scale * std::sqrt(sq / leader.size());
  return f;
}

std::string Fixed2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.2f", v);
  return b;
}

}  // namespace

double ObjectYaw(const Pose7& p) {
  const Eigen::Vector3d y = YAxisOfPose(p);
  return std::atan2(y.y(), y.x()) * 180.0 / kPi;
}

double HandTurn(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return YawBetween(YAxisOfAxisAngle(a), YAxisOfAxisAngle(b));
}

Pose7 ObjectPoseAt(const Demo& d, int64_t t, int object, const std::string& where) {
  const int64_t first_pose = d.joints + 1;
  if (object < 0 || first_pose + 7 * (object + 1) > d.state_dim)
    G2P_FAIL(where, ": states of width ", d.state_dim, " hold no object ", object, " (joints ", d.joints,
             ", the width, then 7 numbers per object)");
  G2P_CHECK(t >= 0 && t < d.steps, where, t, d.steps);
  Pose7 p;
  for (int k = 0; k < 7; ++k) p[k] = d.states[t * d.state_dim + first_pose + 7 * object + k];
  return p;
}

std::optional<CloseEvent> FirstClose(const Demo& d, int object, const std::string& where) {
  if (d.steps > 0) ObjectPoseAt(d, 0, object, where);  // the object is one the states hold
  for (int64_t t = 0; t < d.steps; ++t) {
    if (!(d.actions[t * kActionDim + 6] > 0)) continue;
    CloseEvent e;
    e.step = static_cast<int>(t);
    e.object_index = object;
    for (int k = 0; k < 3; ++k) {
      e.hand[k] = d.ee_pos[t * 3 + k];
      e.hand_ori[k] = d.ee_ori[t * 3 + k];
      e.hand_ori_start[k] = d.ee_ori[k];
    }
    e.object_start = ObjectPoseAt(d, 0, object, where);
    e.object = ObjectPoseAt(d, t, object, where);
    return e;
  }
  return std::nullopt;
}

int NearestObjectAtClose(const std::vector<Demo>& demos, const std::string& where) {
  std::map<int, int> votes;
  for (const Demo& d : demos) {
    const int objects = static_cast<int>((d.state_dim - d.joints - 1) / 7);
    if (objects <= 0) G2P_FAIL(where, ": states of width ", d.state_dim, " hold no object poses");
    const std::optional<CloseEvent> first = FirstClose(d, 0, where);
    if (!first) continue;
    int best = 0;
    double nearest = INFINITY;
    for (int o = 0; o < objects; ++o) {
      const Pose7 p = ObjectPoseAt(d, first->step, o, where);
      const double dist = std::hypot(p[0] - first->hand[0], p[1] - first->hand[1], p[2] - first->hand[2]);
      if (dist < nearest) nearest = dist, best = o;
    }
    ++votes[best];
  }
  int best = 0, most = 0;
  for (const auto& [o, n] : votes)
    if (n > most) most = n, best = o;
  return best;
}

CloseRow Describe(const CloseEvent& e) {
  CloseRow r;
  r.step = e.step;
  for (int k = 0; k < 3; ++k) r.offset_mm[k] = 1000.0 * (e.hand[k] - e.object[k]);
  const Eigen::Vector3d closing = YAxisOfAxisAngle(e.hand_ori), at_start = YAxisOfAxisAngle(e.hand_ori_start);
  r.yaw_to_object = Folded(YawBetween(YAxisOfPose(e.object), closing));
  r.turned = HandTurn(e.hand_ori_start, e.hand_ori);
  r.asked = Folded(YawBetween(at_start, YAxisOfPose(e.object_start)));
  return r;
}

CloseSummary Summarise(const std::vector<std::optional<CloseEvent>>& events) {
  CloseSummary s;
  s.rollouts = static_cast<int>(events.size());
  std::array<std::vector<double>, 2> object_at, hand_at;
  std::vector<double> asked, turned;
  for (const auto& e : events) {
    if (!e) continue;
    ++s.closed;
    for (int k = 0; k < 2; ++k) object_at[k].push_back(e->object_start[k]), hand_at[k].push_back(e->hand[k]);
    const CloseRow r = Describe(*e);
    asked.push_back(r.asked), turned.push_back(r.turned);
  }
  for (int k = 0; k < 2; ++k) s.position[k] = FollowOf(object_at[k], hand_at[k], 1000.0);
  s.turn = FollowOf(asked, turned, 1.0);
  return s;
}

std::string FollowText(const Follow& f) {
  if (!f.slope) return "–";
  // A follower that never moves has a slope (0) and no correlation.
  if (!f.r) return Fixed2(*f.slope) + " (r –)";
  return Fixed2(*f.slope) + " (r " + Fixed2(*f.r) + " [" + Fixed2(f.r_interval.lo) + ", " + Fixed2(f.r_interval.hi) +
         "])";
}

std::string ResidualText(const CloseSummary& s) {
  if (s.closed < 3) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.1f / %.1f", s.position[0].residual, s.position[1].residual);
  return b;
}

std::string SummaryText(const CloseSummary& s) {
  const std::string residual = s.closed < 3 ? "–" : ResidualText(s) + " mm";
  return std::to_string(s.closed) + "/" + std::to_string(s.rollouts) + " closed; x " + FollowText(s.position[0]) +
         "; y " + FollowText(s.position[1]) + "; residual x / y " + residual + "; turn " + FollowText(s.turn);
}

namespace {

nlohmann::json FollowJson(const Follow& f) {
  const auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"slope", opt(f.slope)},
          {"r", opt(f.r)},
          {"r_95", f.r ? nlohmann::json::array({f.r_interval.lo, f.r_interval.hi}) : nlohmann::json(nullptr)},
          {"residual", f.residual}};
}

}  // namespace

nlohmann::json ToJson(const CloseSummary& s) {
  return {{"rollouts", s.rollouts},
          {"closed", s.closed},
          {"x", FollowJson(s.position[0])},
          {"y", FollowJson(s.position[1])},
          {"turn", FollowJson(s.turn)}};
}

nlohmann::json ToJson(const CloseEvent& e) {
  return {{"step", e.step},         {"object_index", e.object_index},
          {"hand", e.hand},         {"hand_ori_start", e.hand_ori_start},
          {"hand_ori", e.hand_ori}, {"object_start", e.object_start},
          {"object", e.object}};
}

CloseEvent CloseEventFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) G2P_FAIL(where, ": a close event is ", j.dump(), ", expected an object");
  CloseEvent e;
  const auto numbers = [&](const char* key, auto& out) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_array() || it->size() != out.size())
      G2P_FAIL(where, ": close event field '", key, "' is ", it == j.end() ? "missing" : it->dump(), ", expected ",
               out.size(), " numbers");
    for (size_t k = 0; k < out.size(); ++k) {
      if (!(*it)[k].is_number())
        G2P_FAIL(where, ": close event field '", key, "' holds ", (*it)[k].dump(), ", expected a number");
      out[k] = (*it)[k].get<double>();
    }
  };
  const auto step = j.find("step");
  if (step == j.end() || !step->is_number_integer() || step->get<int64_t>() < 0)
    G2P_FAIL(where, ": close event field 'step' is ", step == j.end() ? "missing" : step->dump(),
             ", expected a step index ≥ 0");
  e.step = step->get<int>();
  const auto object = j.find("object_index");
  if (object == j.end() || !object->is_number_integer() || object->get<int64_t>() < 0)
    G2P_FAIL(where, ": close event field 'object_index' is ", object == j.end() ? "missing" : object->dump(),
             ", expected an object index ≥ 0");
  e.object_index = object->get<int>();
  numbers("hand", e.hand);
  numbers("hand_ori_start", e.hand_ori_start);
  numbers("hand_ori", e.hand_ori);
  numbers("object_start", e.object_start);
  numbers("object", e.object);
  return e;
}

}  // namespace g2p::analysis
