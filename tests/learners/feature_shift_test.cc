// The feature-map shift against its definition written out: every row a translation of itself by
// whole cells with the edges replicated, each row its own draw in [−s, s]², every draw reachable.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "core/random/rng.h"
#include "learners/policy/feature_shift.h"

namespace g2p::learners {
namespace {

constexpr int64_t kRows = 200, kChannels = 3, kSide = 16;

// Cell (c, y, x) of every row holds c·1000 + y·16 + x, so a cell's value says where it came from.
Tensor Ramp() {
  Tensor t = Tensor::Empty({kRows, kChannels, kSide, kSide});
  for (int64_t i = 0; i < t.numel(); ++i) {
    const int64_t cell = i % (kChannels * kSide * kSide), c = cell / (kSide * kSide), yx = cell % (kSide * kSide);
    t.data()[i] = static_cast<float>(c * 1000 + yx);
  }
  return t;
}

TEST(FeatureShift, EachRowIsATranslationWithReplicatedEdges) {
  Tensor maps = Ramp();
  Rng rng(5, 1);
  RandomShift(maps, 2, rng);
  std::set<std::pair<int64_t, int64_t>> seen;
  for (int64_t n = 0; n < kRows; ++n) {
    const float* row = maps.data() + n * kChannels * kSide * kSide;
    const int64_t centre = static_cast<int64_t>(row[8 * kSide + 8]);  // an interior cell: no clamping
    const int64_t dy = centre / kSide - 8, dx = centre % kSide - 8;
    ASSERT_LE(std::max(std::abs(dy), std::abs(dx)), 2) << n;
    seen.insert({dy, dx});
    for (int64_t c = 0; c < kChannels; ++c)
      for (int64_t y = 0; y < kSide; ++y)
        for (int64_t x = 0; x < kSide; ++x) {
          const int64_t sy = std::clamp<int64_t>(y + dy, 0, kSide - 1), sx = std::clamp<int64_t>(x + dx, 0, kSide - 1);
          ASSERT_EQ(row[(c * kSide + y) * kSide + x], c * 1000 + sy * kSide + sx)
              << n << " " << c << " " << y << " " << x;
        }
  }
  EXPECT_EQ(seen.size(), 25u) << "every shift in [-2, 2]² drawn over 200 rows";
}

TEST(FeatureShift, ZeroLeavesTheMapsAndTheStreamAlone) {
  Tensor maps = Ramp();
  const std::vector<float> before = maps.ToVector();
  Rng used(5, 1), fresh(5, 1);
  RandomShift(maps, 0, used);
  EXPECT_EQ(maps.ToVector(), before);
  EXPECT_EQ(used.Integer(0, 1 << 30), fresh.Integer(0, 1 << 30));
}

TEST(FeatureShift, TheSameStreamShiftsAlike) {
  Tensor a = Ramp(), b = Ramp();
  Rng ra(9, 2), rb(9, 2);
  RandomShift(a, 1, ra);
  RandomShift(b, 1, rb);
  EXPECT_EQ(a.ToVector(), b.ToVector());
}

}  // namespace
}  // namespace g2p::learners
