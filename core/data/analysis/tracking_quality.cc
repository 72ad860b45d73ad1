// Label-quality counts of hand tracking.
#include "core/data/analysis/tracking_quality.h"

#include <Eigen/Dense>

namespace g2p::analysis {
namespace {

Eigen::Vector3d ReportedPalm(const HandStream& h, int64_t t) {
  const float* p = &h.joints[t * kHandJoints * 7];
  return {p[0], p[1], p[2]};
}

Eigen::Vector3d ViewPalm(const HandStream& h, int64_t t) {
  if (h.true_palm.empty()) return ReportedPalm(h, t);
  const double* p = &h.true_palm[t * 7];
  return {p[0], p[1], p[2]};
}

bool InFrustum(const Recording& r, int64_t t, const Eigen::Vector3d& p) {
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = r.T_wc[t * 16 + i];
  const Eigen::Vector3d c = T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
  if (c.z() <= 0) return false;
  const double u = r.K[0] * c.x() / c.z() + r.K[2], v = r.K[4] * c.y() / c.z() + r.K[5];
  return u >= 0 && u < r.width && v >= 0 && v < r.height;
}

}  // namespace

void TrackingCounts::Add(const TrackingCounts& o) {
  hand_seconds += o.hand_seconds;
  dropouts += o.dropouts;
  both_tracked += o.both_tracked;
  flips += o.flips;
  in_view += o.in_view;
  in_view_valid += o.in_view_valid;
}

TrackingCounts MeasureTracking(const Recording& r) {
  TrackingCounts c;
  const int64_t T = r.frames();
  if (T == 0) return c;
  c.hand_seconds = 2.0 * T / r.fps;
  for (int h = 0; h < 2; ++h) {
    const HandStream& hs = r.hand(h);
    for (int64_t t = 0; t < T; ++t) {
      if (t > 0 && hs.tracked[t - 1] && !hs.tracked[t]) ++c.dropouts;
      if (InFrustum(r, t, ViewPalm(hs, t))) {
        ++c.in_view;
        c.in_view_valid += hs.tracked[t];
      }
    }
  }
  for (int64_t t = 1; t < T; ++t) {
    if (!(r.left.tracked[t] && r.left.tracked[t - 1] && r.right.tracked[t] && r.right.tracked[t - 1])) continue;
    const Eigen::Vector3d l0 = ReportedPalm(r.left, t - 1), r0 = ReportedPalm(r.right, t - 1);
    const Eigen::Vector3d l1 = ReportedPalm(r.left, t), r1 = ReportedPalm(r.right, t);
    ++c.both_tracked;
    if ((l0 - r0).norm() < 0.1) continue;  // too close to tell which is which
    c.flips += (l1 - r0).norm() + (r1 - l0).norm() < (l1 - l0).norm() + (r1 - r0).norm();
  }
  return c;
}

}  // namespace g2p::analysis
