// Palm-pose refinement with Ceres.
#include "core/data/gameplay/palm_refinement.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

namespace g2p {
namespace {

constexpr std::array<int, 7> kRigid = {0, 1, 2, 6, 11, 16, 21};  // palm, wrist, metacarpal bases
constexpr int kPalm = 0, kWrist = 1;
constexpr double kSigmaFloor = 1e-5;  // noise-free (synthetic) data must not give infinite weights

const float* Joint(const HandStream& h, int64_t t, int j) {
  return &h.joints[(t * kHandJoints + j) * 7];
}

Eigen::Quaterniond Orientation(const HandStream& h, int64_t t, int j) {
  const float* v = Joint(h, t, j);
  return Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized();
}

Eigen::Vector3d Position(const HandStream& h, int64_t t, int j) {
  const float* v = Joint(h, t, j);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

// Rotation vector of a unit quaternion (the shorter way round).
Eigen::Vector3d Log(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  return aa.angle() * aa.axis();
}

// A rigid joint's observed position against the window's model, in spreads:
// observed − (Exp(ω·dt)·R_t·local + p_k), p_k the palm's position at that frame.
struct RigidPosition {
  std::array<double, 3> observed, local;
  double dt, inv_sigma;
  template <typename T>
  bool operator()(const T* q, const T* p, const T* w, T* r) const {
    const T x[3] = {T(local[0]), T(local[1]), T(local[2])};
    const T turn[3] = {w[0] * T(dt), w[1] * T(dt), w[2] * T(dt)};
    T y[3], z[3];
    ceres::QuaternionRotatePoint(q, x, y);  // q is w, x, y, z: our convention
    ceres::AngleAxisRotatePoint(turn, y, z);
    for (int i = 0; i < 3; ++i) r[i] = (T(observed[i]) - (z[i] + p[i])) * T(inv_sigma);
    return true;
  }
};

// A rigid joint's observed orientation against the model's, Exp(ω·dt)·R_t·in_palm, as the rotation
// vector between them (small-angle: twice the vector part), in spreads.
struct RigidOrientation {
  std::array<double, 4> observed_inverse, in_palm;
  double dt, inv_sigma;
  template <typename T>
  bool operator()(const T* q, const T* w, T* r) const {
    const T turn[3] = {w[0] * T(dt), w[1] * T(dt), w[2] * T(dt)};
    const T in[4] = {T(in_palm[0]), T(in_palm[1]), T(in_palm[2]), T(in_palm[3])};
    const T obs[4] = {T(observed_inverse[0]), T(observed_inverse[1]), T(observed_inverse[2]), T(observed_inverse[3])};
    T e[4], palm[4], joint[4], d[4];
    ceres::AngleAxisToQuaternion(turn, e);
    ceres::QuaternionProduct(e, q, palm);
    ceres::QuaternionProduct(palm, in, joint);
    ceres::QuaternionProduct(obs, joint, d);
    const T side = d[0] < T(0) ? T(-2) : T(2);  // q and −q are one rotation
    for (int i = 0; i < 3; ++i) r[i] = side * d[i + 1] * T(inv_sigma);
    return true;
  }
};

}  // namespace

HandTemplate BuildHandTemplate(const HandStream& h) {
  HandTemplate tmpl;
  const int64_t frames = static_cast<int64_t>(h.tracked.size());
  std::array<Eigen::Vector3d, 7> sum;
  for (auto& s : sum) s.setZero();
  Eigen::Vector4d wrist_sum = Eigen::Vector4d::Zero();
  int64_t n = 0;
  for (int64_t t = 0; t < frames; ++t) {
    if (!h.tracked[t]) continue;
    const Eigen::Quaterniond palm = Orientation(h, t, kPalm);
    const Eigen::Matrix3d Rt = palm.toRotationMatrix().transpose();
    for (size_t k = 0; k < kRigid.size(); ++k) sum[k] += Rt * (Position(h, t, kRigid[k]) - Position(h, t, kPalm));
    Eigen::Quaterniond rel = palm.conjugate() * Orientation(h, t, kWrist);
    if (rel.w() < 0) rel.coeffs() = -rel.coeffs();  // average on one side of the double cover
    wrist_sum += Eigen::Vector4d(rel.w(), rel.x(), rel.y(), rel.z());
    ++n;
  }
  if (n < 10) return tmpl;
  for (size_t k = 0; k < kRigid.size(); ++k)
    for (int i = 0; i < 3; ++i) tmpl.points[k][i] = sum[k][i] / n;
  wrist_sum.normalize();
  tmpl.wrist_in_palm = {wrist_sum[0], wrist_sum[1], wrist_sum[2], wrist_sum[3]};
  // The spreads, from the same frames: palm and wrist orientations disagree by two independent
  // errors (E|Δ|² = 2·3σ² per axis); a joint placed by the tracked palm pose misses by its own and
  // the palm's position errors (2σ² per axis; the palm's rotation error on the 3–6 cm lever is
  // counted in, a slight overestimate).
  const Eigen::Quaterniond wrist_in_palm(wrist_sum[0], wrist_sum[1], wrist_sum[2], wrist_sum[3]);
  double rotation_sq = 0, position_sq = 0;
  for (int64_t t = 0; t < frames; ++t) {
    if (!h.tracked[t]) continue;
    const Eigen::Quaterniond palm = Orientation(h, t, kPalm);
    rotation_sq += Log(wrist_in_palm.conjugate() * palm.conjugate() * Orientation(h, t, kWrist)).squaredNorm();
    for (size_t k = 1; k < kRigid.size(); ++k) {
      const Eigen::Vector3d local(tmpl.points[k][0], tmpl.points[k][1], tmpl.points[k][2]);
      position_sq += (Position(h, t, kRigid[k]) - (palm * local + Position(h, t, kPalm))).squaredNorm();
    }
  }
  tmpl.rotation_sigma = std::max(kSigmaFloor, std::sqrt(rotation_sq / (6.0 * n)));
  tmpl.position_sigma = std::max(kSigmaFloor, std::sqrt(position_sq / (6.0 * n * (kRigid.size() - 1))));
  tmpl.valid = true;
  return tmpl;
}

std::array<double, 7> RefinePalm(const HandStream& h, int64_t t, const HandTemplate& tmpl,
                                 const PalmRefinementConfig& c) {
  const float* raw = Joint(h, t, kPalm);
  std::array<double, 7> out = {raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], raw[6]};
  if (!tmpl.valid || !h.tracked[t]) return out;
  const int64_t frames = static_cast<int64_t>(h.tracked.size());
  // The window: consecutive tracked frames around t (a dropout bounds it; nothing is bridged).
  int64_t a = t, b = t;
  while (a > 0 && t - a < c.window && h.tracked[a - 1]) --a;
  while (b + 1 < frames && b - t < c.window && h.tracked[b + 1]) ++b;
  const Eigen::Quaterniond q0 = Orientation(h, t, kPalm);
  std::array<double, 4> q = {q0.w(), q0.x(), q0.y(), q0.z()};
  std::array<double, 3> w{};
  std::vector<std::array<double, 3>> p(b - a + 1);
  for (int64_t k = a; k <= b; ++k) {
    const Eigen::Vector3d y = Position(h, k, kPalm);
    p[k - a] = {y.x(), y.y(), y.z()};
  }
  ceres::Problem problem;
  const Eigen::Quaterniond wrist_in_palm(tmpl.wrist_in_palm[0], tmpl.wrist_in_palm[1], tmpl.wrist_in_palm[2],
                                         tmpl.wrist_in_palm[3]);
  for (int64_t k = a; k <= b; ++k) {
    const double dt = static_cast<double>(k - t);
    for (size_t j = 0; j < kRigid.size(); ++j) {
      const Eigen::Vector3d y = Position(h, k, kRigid[j]);
      auto* cost = new ceres::AutoDiffCostFunction<RigidPosition, 3, 4, 3, 3>(
          new RigidPosition{{y.x(), y.y(), y.z()}, tmpl.points[j], dt, 1.0 / tmpl.position_sigma});
      problem.AddResidualBlock(cost, new ceres::HuberLoss(c.huber_sigmas), q.data(), p[k - a].data(), w.data());
    }
    for (const auto& [joint, in_palm] : {std::pair{kPalm, Eigen::Quaterniond::Identity()}, {kWrist, wrist_in_palm}}) {
      const Eigen::Quaterniond inv = Orientation(h, k, joint).conjugate();
      auto* cost = new ceres::AutoDiffCostFunction<RigidOrientation, 3, 4, 3>(
          new RigidOrientation{{inv.w(), inv.x(), inv.y(), inv.z()},
                               {in_palm.w(), in_palm.x(), in_palm.y(), in_palm.z()},
                               dt,
                               1.0 / tmpl.rotation_sigma});
      problem.AddResidualBlock(cost, new ceres::HuberLoss(c.huber_sigmas), q.data(), w.data());
    }
  }
  problem.SetManifold(q.data(), new ceres::QuaternionManifold());
  if (a == b) {  // one frame: no motion to fit
    problem.SetParameterBlockConstant(w.data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 30;
  options.num_threads = 1;  // called from parallel extraction already
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Eigen::Quaterniond fitted = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  const std::array<double, 3>& pt = p[t - a];
  return {pt[0], pt[1], pt[2], fitted.w(), fitted.x(), fitted.y(), fitted.z()};
}

}  // namespace g2p
