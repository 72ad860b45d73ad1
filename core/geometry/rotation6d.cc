// 6-D rotations: Gram–Schmidt to orthonormal columns and the geodesic distance, on Var ops.
#include "core/geometry/rotation6d.h"

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
VarT<T> Dot3(const VarT<T>& a, const VarT<T>& b) {
  return Sum(a * b, {1}, true);  // [N, 1]
}

template <typename T>
VarT<T> Normalise(const VarT<T>& a) {
  return a / Sqrt(Dot3(a, a));
}

template <typename T>
VarT<T> Column(const VarT<T>& v, int i) {
  return Slice(v, 1, i, i + 1);  // [N, 1]
}

template <typename T>
VarT<T> Cross(const VarT<T>& a, const VarT<T>& b) {
  const auto ax = Column(a, 0), ay = Column(a, 1), az = Column(a, 2);
  const auto bx = Column(b, 0), by = Column(b, 1), bz = Column(b, 2);
  return Concat<T>({ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx}, 1);
}

}  // namespace

template <typename T>
std::array<VarT<T>, 3> GramSchmidtColumns(const VarT<T>& x) {
  G2P_CHECK(x.dim() == 2 && x.size(1) == 6, ToString(x.shape()));
  const VarT<T> a1 = Slice(x, 1, 0, 3), a2 = Slice(x, 1, 3, 6);
  const VarT<T> b1 = Normalise(a1);
  const VarT<T> b2 = Normalise(a2 - Dot3(b1, a2) * b1);
  return {b1, b2, Cross(b1, b2)};
}

template <typename T>
VarT<T> GeodesicDistance6d(const VarT<T>& a, const VarT<T>& b, double eps) {
  const auto ra = GramSchmidtColumns(a), rb = GramSchmidtColumns(b);
  // tr(R_a R_bᵀ) = Σ_k (column k of R_a) · (column k of R_b)
  const VarT<T> trace = Dot3(ra[0], rb[0]) + Dot3(ra[1], rb[1]) + Dot3(ra[2], rb[2]);  // [N, 1]
  const VarT<T> cosine = Clamp(Scale(AddScalar(trace, -1.0), 0.5), -1.0 + eps, 1.0 - eps);
  return Reshape(Acos(cosine), {a.size(0)});
}

#define G2P_INST(T)                                                   \
  template std::array<VarT<T>, 3> GramSchmidtColumns(const VarT<T>&); \
  template VarT<T> GeodesicDistance6d(const VarT<T>&, const VarT<T>&, double);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
