// The Ceres palm fit: noise-free rigid joints at a known pose are a fixed point; under a
// headset-like noise model (per-joint jitter, a drift shared by the joints) it is closer to the
// true pose than the tracked palm joint, and the template measures the jitter it was given.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "core/data/gameplay/palm_refinement.h"

namespace g2p {
namespace {

// Seven rigid points in the palm frame (as the fit uses) and their joint indices.
const std::array<Eigen::Vector3d, 7> kLocal = {Eigen::Vector3d(0, 0, 0), {-0.004, 0, 0.055}, {0.016, -0.01, 0.04},
                                               {0.018, 0, 0.035},        {0, 0.002, 0.035},  {-0.017, 0, 0.035},
                                               {-0.031, -0.002, 0.035}};
const std::array<int, 7> kIndex = {0, 1, 2, 6, 11, 16, 21};

// The true palm pose at frame t: a turn at constant angular velocity, a smooth curved path.
Eigen::Quaterniond TrueRotation(int t) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * t, Eigen::Vector3d(1, 2, 3).normalized()) *
                            Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()));
}
Eigen::Vector3d TruePosition(int t) {
  return {0.3 + 0.01 * t, -0.1 + 0.05 * std::sin(0.05 * t), 1.0};
}

struct Noise {
  double jitter_m = 0, turn_rad = 0, drift_m = 0;  // per axis; angle of a random-axis turn; AR(1) innovation
};

HandStream Stream(int frames, const Noise& n, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  HandStream h;
  h.joints.assign(frames * kHandJoints * 7, 0.0f);
  h.tracked.assign(frames, 1);
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  for (int t = 0; t < frames; ++t) {
    drift = 0.85 * drift + n.drift_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    for (int k = 0; k < 7; ++k) {
      const Eigen::Vector3d x = TrueRotation(t) * kLocal[k] + TruePosition(t) + drift +
                                n.jitter_m * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
      const Eigen::Quaterniond q = TrueRotation(t) * Eigen::AngleAxisd(n.turn_rad * normal(rng), axis);
      float* j = &h.joints[(t * kHandJoints + kIndex[k]) * 7];
      const float v[7] = {float(x.x()), float(x.y()), float(x.z()), float(q.w()),
                          float(q.x()), float(q.y()), float(q.z())};
      std::copy(v, v + 7, j);
    }
  }
  return h;
}

TEST(PalmRefinement, ExactRigidJointsComeBackUnchanged) {
  HandStream h = Stream(40, Noise{});
  const HandTemplate tmpl = BuildHandTemplate(h);
  ASSERT_TRUE(tmpl.valid);
  for (int k = 0; k < 7; ++k) EXPECT_NEAR((Eigen::Vector3d(tmpl.points[k].data()) - kLocal[k]).norm(), 0.0, 1e-5) << k;
  const auto refined = RefinePalm(h, 20, tmpl);
  const float* raw = &h.joints[20 * kHandJoints * 7];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(refined[i], raw[i], 2e-5);
  const Eigen::Quaterniond a(refined[3], refined[4], refined[5], refined[6]), b(raw[3], raw[4], raw[5], raw[6]);
  EXPECT_LT(a.normalized().angularDistance(b.normalized()), 1e-4);
}

TEST(PalmRefinement, TheTemplateMeasuresTheJitterItWasGiven) {
  const Noise noise{0.0008, 0.01, 0.0};
  const HandTemplate tmpl = BuildHandTemplate(Stream(600, noise));
  ASSERT_TRUE(tmpl.valid);
  // A turn of angle N(0, σ) about a random axis has σ/√3 per axis of its rotation vector.
  EXPECT_NEAR(tmpl.rotation_sigma, 0.01 / std::sqrt(3.0), 0.1 * 0.01 / std::sqrt(3.0));
  // The position spread counts the palm's rotation error on the joints' lever too: a little more.
  EXPECT_GT(tmpl.position_sigma, 0.9 * 0.0008);
  EXPECT_LT(tmpl.position_sigma, 1.4 * 0.0008);
}

TEST(PalmRefinement, UnderHeadsetNoiseItIsCloserToTheTruthThanTheTrackedPalm) {
  // The replica headset's noise (sim_bullet/kitchen/session.cc): 0.8 mm jitter, 0.01 rad turns,
  // an AR(1) drift shared by the joints (innovation 1.5 mm).
  const Noise noise{0.0008, 0.01, 0.0015};
  const int frames = 400;
  const HandStream h = Stream(frames, noise, 7);
  const HandTemplate tmpl = BuildHandTemplate(h);
  double raw_p = 0, raw_r = 0, fit_p = 0, fit_r = 0;
  int n = 0;
  for (int t = 5; t < frames - 5; t += 3, ++n) {
    const float* raw = &h.joints[t * kHandJoints * 7];
    const auto fit = RefinePalm(h, t, tmpl);
    const Eigen::Quaterniond truth = TrueRotation(t);
    raw_p += (Eigen::Vector3d(raw[0], raw[1], raw[2]) - TruePosition(t)).norm();
    fit_p += (Eigen::Vector3d(fit[0], fit[1], fit[2]) - TruePosition(t)).norm();
    raw_r += Eigen::Quaterniond(raw[3], raw[4], raw[5], raw[6]).normalized().angularDistance(truth);
    fit_r += Eigen::Quaterniond(fit[3], fit[4], fit[5], fit[6]).normalized().angularDistance(truth);
  }
  // Six orientation observations (palm and wrist, three frames) against one: about √6 better.
  EXPECT_LT(fit_r / n, 0.6 * raw_r / n) << "raw " << raw_r / n << " rad, refined " << fit_r / n;
  // The drift is shared by every joint: the position gains only the jitter's part, but gains.
  EXPECT_LT(fit_p / n, raw_p / n) << "raw " << raw_p / n << " m, refined " << fit_p / n;
}

}  // namespace
}  // namespace g2p
