// The 6-D rotation convention (columns, not rows) and the geodesic distance.
#include <gtest/gtest.h>

#include <cmath>

#include "core/autodiff/ops.h"
#include "core/geometry/rotation6d.h"
#include "core/testing/gradcheck.h"

namespace g2p {
namespace {

// R = Rz(a)·Rx(b), written out by hand.
std::array<double, 9> Rotation(double a, double b) {
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  return {ca, -sa * cb, sa * sb, sa, ca * cb, -ca * sb, 0, sb, cb};  // row-major
}

// ρ(R) = [c1; c2], the first two columns.
Tensor64 Rho(const std::array<double, 9>& r) {
  return Tensor64::FromVector({1, 6}, {r[0], r[3], r[6], r[1], r[4], r[7]});
}

TEST(Rotation6d, GramSchmidtRecoversTheColumnsOfR) {
  const auto r = Rotation(0.7, -0.4);
  const auto cols = GramSchmidtColumns(Constant(Rho(r)));
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(cols[k].value().at({0, i}), r[i * 3 + k], 1e-12) << k << i;
}

TEST(Rotation6d, RowsConventionWouldGiveTheTranspose) {
  // Pins the convention: feeding the first two ROWS (pytorch3d's) yields Rᵀ, not R.
  const auto r = Rotation(0.7, -0.4);
  const Tensor64 rows = Tensor64::FromVector({1, 6}, {r[0], r[1], r[2], r[3], r[4], r[5]});
  const auto cols = GramSchmidtColumns(Constant(rows));
  EXPECT_NEAR(cols[0].value().at({0, 1}), r[1], 1e-12);  // column 0 of Rᵀ is row 0 of R
  EXPECT_GT(std::abs(cols[0].value().at({0, 1}) - r[3]), 0.1);
}

TEST(Rotation6d, GeodesicIsTheRelativeAngle) {
  const Var64 d = GeodesicDistance6d(Constant(Rho(Rotation(0.3, 0.0))), Constant(Rho(Rotation(1.2, 0.0))));
  EXPECT_NEAR(d.value().item(), 0.9, 1e-6);
  const Var64 same = GeodesicDistance6d(Constant(Rho(Rotation(0.3, 0.2))), Constant(Rho(Rotation(0.3, 0.2))));
  EXPECT_NEAR(same.value().item(), 0.0, 2e-3);  // clamped at 1 − 1e-6: arccos gives ~1.4e-3
}

TEST(Rotation6d, GeodesicGradientMatchesFiniteDifferences) {
  Tensor64 a = Tensor64::FromVector({2, 6}, {1, 0.2, -0.1, 0.1, 1, 0.3, 0.5, 0.5, 0.1, -0.4, 0.6, 0.2});
  Tensor64 b = Tensor64::FromVector({2, 6}, {0.9, -0.3, 0.2, 0.2, 0.8, -0.5, 0.1, 1, 0, 1, 0, 0.3});
  const auto report =
      testing::GradCheck([](const std::vector<Var64>& x) { return GeodesicDistance6d(x[0], x[1]); }, {a, b});
  EXPECT_TRUE(report.ok) << report.worst;
}

}  // namespace
}  // namespace g2p
