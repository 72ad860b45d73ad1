// eˣ for the elementwise loops of activations and softmax. std::exp is a libm call per element,
// which keeps those loops scalar (it was 8–13 % of the SmolVLA-like model's time); ExpOf<float>
// is Cephes' expf — range reduction by ln 2 in two parts, a degree-6 polynomial, the exponent
// put in by integer arithmetic — written branch-free so GCC vectorises the loops it is inlined
// into. Relative error ≤ 2 ulp on [−87, 88]; below −87.3 the result is 0 (so a −∞ mask gives an
// exact 0), above 88 it saturates at e⁸⁸ (≈ 1.65e38) instead of +∞; NaN stays NaN. ExpOf<double>
// is std::exp: the gradient checks run in double and see the exact function.
#pragma once

#include <cmath>
#include <cstdint>
#include <bit>

namespace g2p {

template <typename T>
inline T ExpOf(T x) {
  return std::exp(x);
}

template <>
inline float ExpOf<float>(float x) {
  const bool nan = x != x;
  float v = x < -88.0f ? -88.0f : (x > 88.0f ? 88.0f : x);
  // n = round(v·log₂e) by the 1.5·2²³ trick: std::floor would keep GCC from vectorising.
  const float n = (v * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  v = v - n * 0.693359375f - n * -2.12194440e-4f;
  const float z = v * v;
  float p = 1.9875691500e-4f;
  p = p * v + 1.3981999507e-3f;
  p = p * v + 8.3334519073e-3f;
  p = p * v + 4.1665795894e-2f;
  p = p * v + 1.6666665459e-1f;
  p = p * v + 5.0000001201e-1f;
  p = p * z + v + 1.0f;
  const float scale = std::bit_cast<float>((static_cast<int32_t>(n) + 127) << 23);  // 2ⁿ; n = −127 gives +0
  const float y = p * scale;
  return nan ? x : (x < -87.33f ? 0.0f : y);
}

}  // namespace g2p
