// Gaussian mixtures on 3-D points (approach directions) fitted by EM, and the number of
// components that BIC prefers: Table V's "unimodal groups" asks whether one Gaussian explains
// a task group's approach directions best.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace g2p::analysis {

struct MixtureFit {
  int components = 0;
  double log_likelihood = 0;  // Σ over points, natural log
  double bic = 0;             // −2 log L + p ln n, p = k·(3 + 6) + (k − 1) free parameters
};

// Full-covariance EM from k-means++ starts (seeded: the same points give the same fit), best of
// `restarts`; `ridge` is added to every covariance's diagonal so tight clusters stay proper.
MixtureFit FitMixture(const std::vector<Eigen::Vector3d>& points, int components, uint64_t seed = 0, int restarts = 4,
                      double ridge = 1e-4);

// The k in [1, max_components] with the lowest BIC.
int ComponentsByBic(const std::vector<Eigen::Vector3d>& points, int max_components = 3);

}  // namespace g2p::analysis
