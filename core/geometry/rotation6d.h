// The 6-D rotation representation of Eq. 2 (Zhou et al. 2019) and the geodesic distance, as
// differentiable functions of Vars for losses.
//
// Convention (docs/formats.md): ρ(R) = the first two COLUMNS of R stacked [c1; c2]; back to R by
// Gram–Schmidt b1 = a1/‖a1‖, b2 = normalise(a2 − (b1·a2) b1), b3 = b1 × b2, as columns.
// (pytorch3d keeps rows instead; a test pins ours.)
#pragma once

#include <array>

#include "core/autodiff/var.h"

namespace g2p {

// x [N, 6] → the three orthonormal columns b1, b2, b3, each [N, 3].
template <typename T>
std::array<VarT<T>, 3> GramSchmidtColumns(const VarT<T>& x);

// θ = arccos((tr(R̂ Rᵀ) − 1) / 2) per row for rotations given in 6-D, [N, 6] × [N, 6] → [N].
// The cosine is clamped to [−1 + ε, 1 − ε] so the gradient stays finite at θ = 0.
template <typename T>
VarT<T> GeodesicDistance6d(const VarT<T>& a, const VarT<T>& b, double eps = 1e-6);

}  // namespace g2p
