// EM for Gaussian mixtures in 3-D.
#include "core/data/analysis/gmm.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/random/rng.h"
#include "core/util/check.h"

namespace g2p::analysis {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

struct Component {
  double weight;
  Vector3d mean;
  Matrix3d cov;
};

double LogDensity(const Component& c, const Vector3d& x) {
  const Eigen::LLT<Matrix3d> llt(c.cov);
  const Vector3d z = llt.matrixL().solve(x - c.mean);
  const double log_det = 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  return -0.5 * (z.squaredNorm() + log_det + 3.0 * std::log(2.0 * std::numbers::pi));
}

double LogSumExp(const std::vector<double>& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (double x : v) m = std::max(m, x);
  if (!std::isfinite(m)) return m;
  double s = 0;
  for (double x : v) s += std::exp(x - m);
  return m + std::log(s);
}

// k-means++ seeding: the first centre uniformly, each next one with probability ∝ squared distance.
std::vector<Vector3d> Seeds(const std::vector<Vector3d>& pts, int k, Rng& rng) {
  std::vector<Vector3d> c = {pts[static_cast<size_t>(rng.Uniform() * pts.size()) % pts.size()]};
  while (static_cast<int>(c.size()) < k) {
    std::vector<double> d2(pts.size());
    double total = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      d2[i] = std::numeric_limits<double>::infinity();
      for (const Vector3d& m : c) d2[i] = std::min(d2[i], (pts[i] - m).squaredNorm());
      total += d2[i];
    }
    double u = rng.Uniform() * total;
    size_t pick = pts.size() - 1;
    for (size_t i = 0; i < pts.size(); ++i)
      if ((u -= d2[i]) <= 0) {
        pick = i;
        break;
      }
    c.push_back(pts[pick]);
  }
  return c;
}

double RunEm(const std::vector<Vector3d>& pts, std::vector<Component>& comp, double ridge) {
  const size_t n = pts.size(), k = comp.size();
  std::vector<double> resp(n * k), row(k);
  double last = -std::numeric_limits<double>::infinity(), ll = last;
  for (int iter = 0; iter < 200; ++iter) {
    ll = 0;  // E step
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < k; ++j) row[j] = std::log(comp[j].weight) + LogDensity(comp[j], pts[i]);
      const double norm = LogSumExp(row);
      ll += norm;
      for (size_t j = 0; j < k; ++j) resp[i * k + j] = std::exp(row[j] - norm);
    }
    for (size_t j = 0; j < k; ++j) {  // M step
      double w = 0;
      Vector3d mean = Vector3d::Zero();
      for (size_t i = 0; i < n; ++i) w += resp[i * k + j], mean += resp[i * k + j] * pts[i];
      if (w < 1e-12) continue;  // an empty component keeps its parameters
      mean /= w;
      Matrix3d cov = Matrix3d::Zero();
      for (size_t i = 0; i < n; ++i) cov += resp[i * k + j] * (pts[i] - mean) * (pts[i] - mean).transpose();
      comp[j] = {w / n, mean, cov / w + ridge * Matrix3d::Identity()};
    }
    if (std::abs(ll - last) < 1e-9 * std::max(1.0, std::abs(ll))) break;
    last = ll;
  }
  return ll;
}

}  // namespace

MixtureFit FitMixture(const std::vector<Vector3d>& points, int components, uint64_t seed, int restarts, double ridge) {
  G2P_CHECK(components >= 1 && static_cast<size_t>(components) <= points.size(), components, points.size());
  Rng rng(seed, 0x6d6d);
  MixtureFit best;
  best.log_likelihood = -std::numeric_limits<double>::infinity();
  for (int r = 0; r < (components == 1 ? 1 : restarts); ++r) {
    std::vector<Component> comp;
    Matrix3d spread = Matrix3d::Zero();
    Vector3d mean = Vector3d::Zero();
    for (const Vector3d& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    for (const Vector3d& p : points) spread += (p - mean) * (p - mean).transpose();
    spread = spread / static_cast<double>(points.size()) + ridge * Matrix3d::Identity();
    for (const Vector3d& c : Seeds(points, components, rng)) comp.push_back({1.0 / components, c, spread});
    const double ll = RunEm(points, comp, ridge);
    if (ll > best.log_likelihood) best.log_likelihood = ll;
  }
  best.components = components;
  const double params = components * 9.0 + (components - 1);
  best.bic = -2.0 * best.log_likelihood + params * std::log(static_cast<double>(points.size()));
  return best;
}

int ComponentsByBic(const std::vector<Vector3d>& points, int max_components) {
  int best_k = 1;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= max_components && static_cast<size_t>(k) <= points.size(); ++k) {
    const double bic = FitMixture(points, k).bic;
    if (bic < best) best = bic, best_k = k;
  }
  return best_k;
}

}  // namespace g2p::analysis
