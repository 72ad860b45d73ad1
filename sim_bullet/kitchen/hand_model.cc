// The hand model: per-finger kinematic chains on the wrist frame.
#include "sim_bullet/kitchen/hand_model.h"

#include <algorithm>
#include <numbers>

namespace g2p::kitchen {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Right hand, hand frame, metres (size 1). Finger f: base of its metacarpal on the wrist,
// then metacarpal, proximal, intermediate, distal lengths (the thumb has no intermediate:
// metacarpal, proximal, distal, and a zero-length slot so the table stays rectangular).
struct FingerSpec {
  Eigen::Vector3d base;
  std::array<double, 4> bones;
  double splay;  // rest abduction of the metacarpal toward the thumb side (+x), radians
};
const std::array<FingerSpec, 5> kFingers = {{
    {{0.020, -0.010, -0.015}, {0.045, 0.035, 0.030, 0.0}, 0.70},      // thumb
    {{0.022, 0.0, -0.020}, {0.068, 0.040, 0.024, 0.020}, 0.08},       // index
    {{0.004, 0.0, -0.020}, {0.065, 0.044, 0.028, 0.021}, 0.0},        // middle
    {{-0.013, 0.0, -0.020}, {0.060, 0.041, 0.026, 0.020}, -0.08},     // ring
    {{-0.027, -0.002, -0.020}, {0.055, 0.033, 0.018, 0.018}, -0.17},  // little
}};
// Flexion limits (radians) at the joints after the metacarpal: MCP, PIP, DIP (thumb: MCP, IP).
constexpr std::array<double, 3> kFlexMax = {90 * kDeg, 105 * kDeg, 80 * kDeg};
constexpr double kSpreadMax = 15 * kDeg;

Eigen::Quaterniond AxisAngle(double a, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, axis));
}

}  // namespace

HandModel::HandModel(Side side, HandShape shape) : side_(side), size_(shape.size) {}

double HandModel::BoneLength(int finger, int bone) const {
  return kFingers[finger].bones[bone] * size_;
}

std::array<Joint, kJoints> HandModel::Joints(const HandPose& pose) const {
  std::array<Joint, kJoints> local;  // right-hand frame first; the left hand mirrors x below
  local[1] = {Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()};
  local[0] = {Eigen::Vector3d(0.004, 0.0, -0.055) * size_, Eigen::Quaterniond::Identity()};  // palm centre
  for (int f = 0; f < 5; ++f) {
    const FingerSpec& s = kFingers[f];
    const double curl = std::clamp(pose.curl[f], 0.0, 1.0), spread = std::clamp(pose.spread[f], -1.0, 1.0);
    const int first = f == 0 ? 2 : 6 + 5 * (f - 1);
    const int bones = f == 0 ? 3 : 4;
    Eigen::Vector3d p = s.base * size_;
    // The thumb's metacarpal points out and forward and rolls toward the palm as it curls.
    // Abduction about +y turns a −z bone toward −x, so splay toward the thumb side (+x) is negative.
    Eigen::Quaterniond q = AxisAngle(-(s.splay + (f == 0 ? 0.0 : spread * kSpreadMax)), Eigen::Vector3d::UnitY());
    if (f == 0)
      q = q * AxisAngle(-0.6 - 0.5 * curl, Eigen::Vector3d::UnitZ()) *
          AxisAngle(spread * kSpreadMax, Eigen::Vector3d::UnitY());
    for (int b = 0; b <= bones; ++b) {
      local[first + b] = {p, q};
      if (b == bones) break;  // the tip
      p += q * Eigen::Vector3d(0, 0, -s.bones[b] * size_);
      // Flexion after the metacarpal bends the chain toward the palm (−y): about +x.
      const double flex = b < 3 ? curl * kFlexMax[std::min(b, 2)] * (f == 0 ? 0.8 : 1.0) : 0.0;
      if (b + 1 < bones) q = q * AxisAngle(-flex, Eigen::Vector3d::UnitX());
    }
  }
  std::array<Joint, kJoints> world;
  const Eigen::Matrix3d mirror =
      side_ == Side::kLeft ? Eigen::Vector3d(-1, 1, 1).asDiagonal().toDenseMatrix() : Eigen::Matrix3d::Identity();
  for (int j = 0; j < kJoints; ++j) {
    // Mirroring positions through x and conjugating rotations by the mirror keeps them proper.
    const Eigen::Vector3d p = mirror * local[j].position;
    const Eigen::Matrix3d r = mirror * local[j].orientation.toRotationMatrix() * mirror;
    world[j].position = pose.wrist * p;
    world[j].orientation = Eigen::Quaterniond(pose.wrist.linear() * r).normalized();
  }
  return world;
}

}  // namespace g2p::kitchen
