// Shape and stride arithmetic shared by tensors and ops: sizes, row-major strides, broadcasting.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace g2p {

using Shape = std::vector<int64_t>;

int64_t NumElements(const Shape& shape);
Shape RowMajorStrides(const Shape& shape);
// For a shape read from a file: true when every size is non-negative and the product of the
// sizes, a zero counted as one, is at most `limit`, so neither the element count nor any stride
// can overflow (a zero-sized tensor of shape (0, 2^62, 2^20) holds no data yet has such strides).
bool ShapeWithin(const Shape& shape, int64_t limit);
// Resolves a possibly negative axis against a rank; fails with the axis and rank on error.
int NormalizeAxis(int axis, int rank);
// NumPy broadcasting of two shapes; fails naming both shapes when they are incompatible.
Shape BroadcastShapes(const Shape& a, const Shape& b);
std::string ToString(const Shape& shape);

// A shape seen as [outer, n, inner] around one axis: how axis-wise ops (softmax, concat,
// index-select, reductions) walk contiguous data.
struct AxisSplit {
  int64_t outer = 1, n = 1, inner = 1;
};
AxisSplit SplitAt(const Shape& shape, int axis);  // axis may be negative

}  // namespace g2p
