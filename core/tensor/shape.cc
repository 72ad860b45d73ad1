// Shape and stride arithmetic shared by tensors and ops.
#include "core/tensor/shape.h"

#include <algorithm>

#include "core/util/check.h"

namespace g2p {

int64_t NumElements(const Shape& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

Shape RowMajorStrides(const Shape& shape) {
  Shape strides(shape.size());
  int64_t s = 1;
  for (int i = static_cast<int>(shape.size()) - 1; i >= 0; --i) {
    strides[i] = s;
    s *= shape[i];
  }
  return strides;
}

bool ShapeWithin(const Shape& shape, int64_t limit) {
  int64_t extent = 1;
  for (int64_t d : shape) {
    if (d < 0) return false;
    const int64_t counted = std::max<int64_t>(d, 1);
    if (extent > limit / counted) return false;
    extent *= counted;
  }
  return extent <= limit;
}

int NormalizeAxis(int axis, int rank) {
  const int a = axis < 0 ? axis + rank : axis;
  G2P_CHECK(a >= 0 && a < std::max(rank, 1), axis, rank);
  return a;
}

Shape BroadcastShapes(const Shape& a, const Shape& b) {
  const size_t rank = std::max(a.size(), b.size());
  Shape out(rank);
  for (size_t i = 0; i < rank; ++i) {
    const int64_t da = i < rank - a.size() ? 1 : a[i - (rank - a.size())];
    const int64_t db = i < rank - b.size() ? 1 : b[i - (rank - b.size())];
    G2P_CHECK(da == db || da == 1 || db == 1, ToString(a), ToString(b));
    out[i] = da == 1 ? db : da;
  }
  return out;
}

AxisSplit SplitAt(const Shape& s, int axis) {
  AxisSplit a;
  const int ax = NormalizeAxis(axis, static_cast<int>(s.size()));
  for (int d = 0; d < ax; ++d) a.outer *= s[d];
  a.n = s[ax];
  for (size_t d = ax + 1; d < s.size(); ++d) a.inner *= s[d];
  return a;
}

std::string ToString(const Shape& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(shape[i]);
  }
  s += ')';
  return s;
}

}  // namespace g2p
