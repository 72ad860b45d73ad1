// Finger curl from joint positions.
#include "core/data/gameplay/finger_curl.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace g2p {
namespace {

struct V3 {
  double x, y, z;
};
V3 Sub(const float* a, const float* b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double Angle(const V3& a, const V3& b) {
  const double dot = a.x * b.x + a.y * b.y + a.z * b.z;
  const double na = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), nb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
  if (na <= 0 || nb <= 0) return 0.0;
  return std::acos(std::clamp(dot / (na * nb), -1.0, 1.0));
}

}  // namespace

double FingerCurl(const float* j) {
  double total = 0;
  for (int f = 0; f < 4; ++f) {
    const int m = 6 + 5 * f;  // metacarpal, proximal, intermediate, distal, tip
    const float* p = j + 7 * m;
    // Sum of the bend at MCP, PIP and DIP: robust to where along the chain the bend happens.
    const V3 b0 = Sub(p + 7, p), b1 = Sub(p + 14, p + 7), b2 = Sub(p + 21, p + 14), b3 = Sub(p + 28, p + 21);
    total += Angle(b0, b1) + Angle(b1, b2) + Angle(b2, b3);
  }
  return total / 4.0 / (std::numbers::pi / 2.0);
}

}  // namespace g2p
