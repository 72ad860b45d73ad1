// Palm-pose refinement with Ceres.
#include "core/gameplay/palm_refinement.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <vector>

namespace g2p {
namespace {

constexpr std::array<int, 7> kRigid = {0, 1, 2, 6, 11, 16, 21};  // palm, wrist, metacarpal bases

// observed joint − (R(q)·template + p)
struct JointResidual {
  std::array<double, 3> observed, local;
  template <typename T>
  bool operator()(const T* q, const T* p, T* r) const {
    const T x[3] = {T(local[0]), T(local[1]), T(local[2])};
    T y[3];
    ceres::QuaternionRotatePoint(q, x, y);  // q is w, x, y, z: our convention
    for (int i = 0; i < 3; ++i) r[i] = T(observed[i]) - (y[i] + p[i]);
    return true;
  }
};

// w · (q − q_observed), both on the same side of the quaternion double cover.
struct OrientationPrior {
  std::array<double, 4> observed;
  double w;
  template <typename T>
  bool operator()(const T* q, T* r) const {
    for (int i = 0; i < 4; ++i) r[i] = T(w) * (q[i] - T(observed[i]));
    return true;
  }
};

struct Smoothness {
  double wp, wq;
  template <typename T>
  bool operator()(const T* q0, const T* p0, const T* q1, const T* p1, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = T(wp) * (p1[i] - p0[i]);
    for (int i = 0; i < 4; ++i) r[3 + i] = T(wq) * (q1[i] - q0[i]);  // neighbours share a hemisphere (see below)
    return true;
  }
};

const float* Joint(const HandStream& h, int64_t t, int j) {
  return &h.joints[(t * kHandJoints + j) * 7];
}

}  // namespace

HandTemplate BuildHandTemplate(const HandStream& h) {
  HandTemplate tmpl;
  const int64_t frames = static_cast<int64_t>(h.tracked.size());
  std::array<Eigen::Vector3d, 7> sum;
  for (auto& s : sum) s.setZero();
  int64_t n = 0;
  for (int64_t t = 0; t < frames; ++t) {
    if (!h.tracked[t]) continue;
    const float* palm = Joint(h, t, 0);
    const Eigen::Quaterniond q(palm[3], palm[4], palm[5], palm[6]);
    const Eigen::Matrix3d Rt = q.normalized().toRotationMatrix().transpose();
    for (size_t k = 0; k < kRigid.size(); ++k) {
      const float* j = Joint(h, t, kRigid[k]);
      sum[k] += Rt * Eigen::Vector3d(j[0] - palm[0], j[1] - palm[1], j[2] - palm[2]);
    }
    ++n;
  }
  if (n < 10) return tmpl;
  for (size_t k = 0; k < kRigid.size(); ++k)
    for (int i = 0; i < 3; ++i) tmpl.points[k][i] = sum[k][i] / n;
  tmpl.valid = true;
  return tmpl;
}

std::array<double, 7> RefinePalm(const HandStream& h, int64_t t, const HandTemplate& tmpl,
                                 const PalmRefinementConfig& c) {
  const float* raw = Joint(h, t, 0);
  std::array<double, 7> out = {raw[0], raw[1], raw[2], raw[3], raw[4], raw[5], raw[6]};
  if (!tmpl.valid || !h.tracked[t]) return out;
  const int64_t frames = static_cast<int64_t>(h.tracked.size());
  // The window: consecutive tracked frames around t (a dropout bounds it; nothing is bridged).
  int64_t a = t, b = t;
  while (a > 0 && t - a < c.window && h.tracked[a - 1]) --a;
  while (b + 1 < frames && b - t < c.window && h.tracked[b + 1]) ++b;
  const int64_t m = b - a + 1;
  std::vector<std::array<double, 4>> q(m);
  std::vector<std::array<double, 3>> p(m);
  for (int64_t k = 0; k < m; ++k) {
    const float* palm = Joint(h, a + k, 0);
    q[k] = {palm[3], palm[4], palm[5], palm[6]};
    p[k] = {palm[0], palm[1], palm[2]};
    if (k > 0) {  // q and −q are one rotation: keep neighbours on the same side for the smoothness term
      double dot = 0;
      for (int i = 0; i < 4; ++i) dot += q[k][i] * q[k - 1][i];
      if (dot < 0)
        for (double& v : q[k]) v = -v;
    }
  }
  ceres::Problem problem;
  for (int64_t k = 0; k < m; ++k) {
    for (size_t j = 0; j < kRigid.size(); ++j) {
      const float* obs = Joint(h, a + k, kRigid[j]);
      auto* cost = new ceres::AutoDiffCostFunction<JointResidual, 3, 4, 3>(
          new JointResidual{{obs[0], obs[1], obs[2]}, tmpl.points[j]});
      problem.AddResidualBlock(cost, new ceres::HuberLoss(c.huber_m), q[k].data(), p[k].data());
    }
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<OrientationPrior, 4, 4>(new OrientationPrior{q[k], c.orientation_lever}),
        nullptr, q[k].data());
    problem.SetManifold(q[k].data(), new ceres::QuaternionManifold());
    if (k > 0) {
      auto* smooth = new ceres::AutoDiffCostFunction<Smoothness, 7, 4, 3, 4, 3>(
          new Smoothness{c.smooth_position, c.smooth_rotation});
      problem.AddResidualBlock(smooth, nullptr, q[k - 1].data(), p[k - 1].data(), q[k].data(), p[k].data());
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 30;
  options.num_threads = 1;  // called from parallel extraction already
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const int64_t k = t - a;
  out = {p[k][0], p[k][1], p[k][2], q[k][0], q[k][1], q[k][2], q[k][3]};
  return out;
}

}  // namespace g2p
