// Tensor storage, views, broadcasting and the broadcast-gradient reduction.
#include <gtest/gtest.h>

#include "core/tensor/broadcast.h"
#include "core/tensor/tensor.h"
#include "core/util/check.h"

namespace g2p {
namespace {

Tensor Iota(const Shape& s) {
  Tensor t = Tensor::Empty(s);
  for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = static_cast<float>(i);
  return t;
}

TEST(Tensor, ReshapeOfContiguousIsAView) {
  Tensor t = Iota({2, 3});
  Tensor r = t.Reshape({3, -1});
  EXPECT_EQ(r.shape(), Shape({3, 2}));
  EXPECT_EQ(r.data(), t.data());
  EXPECT_THROW(t.Reshape({4, -1}), Error);
}

TEST(Tensor, TransposeAndPermuteReadStrided) {
  const Tensor t = Iota({2, 3, 4});
  const Tensor p = t.Permute({2, 0, 1});  // p[k][i][j] = t[i][j][k]
  EXPECT_FALSE(p.is_contiguous());
  EXPECT_EQ(p.at({3, 1, 2}), t.at({1, 2, 3}));
  const Tensor c = p.Contiguous();
  EXPECT_TRUE(c.is_contiguous());
  EXPECT_EQ(c.data()[3 * 6 + 1 * 3 + 2], t.at({1, 2, 3}));
  EXPECT_EQ(t.Transpose(0, 2).at({3, 2, 1}), t.at({1, 2, 3}));
}

TEST(Tensor, SliceWithStepAndWriteThroughView) {
  Tensor t = Iota({3, 7});
  const Tensor s = t.Slice(1, 1, 6, 2);  // columns 1, 3, 5
  EXPECT_EQ(s.shape(), Shape({3, 3}));
  EXPECT_EQ(s.at({2, 1}), 2 * 7 + 3);
  Tensor z = Tensor::Zeros({3, 7});
  z.Slice(1, 1, 6, 2).CopyFrom(s);
  EXPECT_EQ(z.at({2, 3}), 17);
  EXPECT_EQ(z.at({2, 2}), 0);
}

TEST(Tensor, CastToDoubleAndBack) {
  const Tensor t = Iota({4});
  const Tensor64 d = t.Cast<double>();
  EXPECT_EQ(d.at({3}), 3.0);
  EXPECT_EQ(d.Cast<float>().ToVector(), t.ToVector());
}

TEST(Broadcast, ShapesFollowNumpyAndRejectMismatch) {
  EXPECT_EQ(BroadcastShapes({2, 1, 3}, {4, 1}), Shape({2, 4, 3}));
  EXPECT_EQ(BroadcastShapes({}, {5}), Shape({5}));
  EXPECT_THROW(BroadcastShapes({2, 3}, {4}), Error);
}

TEST(Broadcast, SumToShapeInvertsExpand) {
  const Tensor g = Iota({2, 4, 3});
  const Tensor s = SumToShape(g, {4, 1});  // sum over axes 0 and 2
  for (int64_t j = 0; j < 4; ++j) {
    double want = 0;
    for (int64_t i = 0; i < 2; ++i)
      for (int64_t k = 0; k < 3; ++k) want += g.at({i, j, k});
    EXPECT_EQ(s.at({j, 0}), want);
  }
  const Tensor e = ExpandTo(Iota({3}), {2, 3});
  EXPECT_EQ(e.at({1, 2}), 2);
}

TEST(Check, MessageNamesTheValues) {
  try {
    const int rank = 3;
    G2P_CHECK(rank == 4, rank);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rank == 4"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("= [3]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace g2p
