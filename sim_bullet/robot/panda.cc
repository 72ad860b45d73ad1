// Panda kinematics.
#include "sim_bullet/robot/panda.h"

#include <Eigen/Dense>
#include <numbers>

namespace g2p::robot {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

struct Dh {
  double a, d, alpha;  // modified DH: Rx(alpha_{i-1}) · Tx(a_{i-1}) · Rz(theta_i) · Tz(d_i)
};
// Franka's published parameters (frankaemika.github.io, "Robot and interface specifications").
constexpr std::array<Dh, kArmJoints + 1> kDh = {{{0, 0.333, 0},
                                                 {0, 0, -kPi / 2},
                                                 {0, 0.316, kPi / 2},
                                                 {0.0825, 0, kPi / 2},
                                                 {-0.0825, 0.384, -kPi / 2},
                                                 {0, 0, kPi / 2},
                                                 {0.088, 0, kPi / 2},
                                                 {0, 0.107, 0}}};  // the flange

Isometry3d Link(const Dh& p, double theta) {
  return Isometry3d(Eigen::AngleAxisd(p.alpha, Vector3d::UnitX())) * Eigen::Translation3d(p.a, 0, 0) *
         Eigen::AngleAxisd(theta, Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, p.d);
}

}  // namespace

const JointLimits& PandaLimits() {
  static const JointLimits limits = [] {
    JointLimits l;
    l.lower << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973;
    l.upper << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973;
    return l;
  }();
  return limits;
}

Joints PandaHome() {
  Joints q;
  q << 0, kPi / 16, 0, -kPi / 2 - kPi / 3, 0, kPi - 0.2, kPi / 4;
  return q;
}

std::array<Isometry3d, kArmJoints + 1> PandaFrames(const Joints& q) {
  std::array<Isometry3d, kArmJoints + 1> f;
  Isometry3d t = Isometry3d::Identity();
  for (int i = 0; i < kArmJoints; ++i) f[i] = t = t * Link(kDh[i], q[i]);
  // Flange, then the hand: turned −45° about the flange axis, the TCP between the pads.
  f[kArmJoints] = t * Link(kDh[kArmJoints], 0) * Eigen::AngleAxisd(-kPi / 4, Vector3d::UnitZ()) *
                  Eigen::Translation3d(0, 0, kFlangeToTcp);
  return f;
}

Isometry3d PandaTcp(const Joints& q) {
  return PandaFrames(q)[kArmJoints];
}

Eigen::Matrix<double, 6, kArmJoints> PandaJacobian(const Joints& q) {
  const auto f = PandaFrames(q);
  const Vector3d tcp = f[kArmJoints].translation();
  Eigen::Matrix<double, 6, kArmJoints> j;
  for (int i = 0; i < kArmJoints; ++i) {
    const Vector3d z = f[i].linear().col(2), p = f[i].translation();
    j.col(i) << z.cross(tcp - p), z;
  }
  return j;
}

IkResult SolvePandaIk(const Joints& seed, const Isometry3d& target, int iterations) {
  const JointLimits& lim = PandaLimits();
  IkResult r{seed, 0, 0};
  for (int it = 0; it <= iterations; ++it) {
    const Isometry3d now = PandaTcp(r.q);
    const Vector3d dp = target.translation() - now.translation();
    const Eigen::AngleAxisd rot(target.linear() * now.linear().transpose());
    const Vector3d dr = rot.angle() * rot.axis();
    r.position_error = dp.norm();
    r.rotation_error = std::abs(rot.angle());
    if (it == iterations || (r.position_error < 1e-5 && r.rotation_error < 1e-4)) break;
    Eigen::Matrix<double, 6, 1> e;
    e << dp, dr;
    const auto j = PandaJacobian(r.q);
    constexpr double kDamping = 0.02;
    const Eigen::Matrix<double, 6, 6> jjt =
        j * j.transpose() + kDamping * kDamping * Eigen::Matrix<double, 6, 6>::Identity();
    const Eigen::Matrix<double, kArmJoints, 6> pinv =
        j.transpose() * jjt.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
    const Joints null = (Eigen::Matrix<double, kArmJoints, kArmJoints>::Identity() - pinv * j) * (0.1 * (seed - r.q));
    r.q = (r.q + pinv * e + null).cwiseMax(lim.lower).cwiseMin(lim.upper);
  }
  return r;
}

}  // namespace g2p::robot
