// The large-buffer cache: a loop reusing its sizes is served from the cache, and one whose sizes
// keep changing does not grow it beyond what was ever in use at once.
#include "core/tensor/allocator.h"

#include <gtest/gtest.h>

#include <vector>

namespace g2p {
namespace {

constexpr size_t kBlock = 64 << 10;  // the cache's granule and smallest cached size

TEST(BufferCache, ALoopThatReusesItsSizesIsServedFromTheCache) {
  ReleaseCachedBuffers();
  const BufferCacheStats before = GetBufferCacheStats();
  for (int round = 0; round < 5; ++round) {  // a training step: these live at once, then all freed
    std::vector<void*> step;
    for (size_t i = 1; i <= 10; ++i) step.push_back(AllocateBuffer(i * kBlock));
    for (size_t i = 1; i <= 10; ++i) FreeBuffer(step[i - 1], i * kBlock);
  }
  const BufferCacheStats after = GetBufferCacheStats();
  EXPECT_EQ(after.misses - before.misses, 10u);  // the first round only
  EXPECT_EQ(after.hits - before.hits, 40u);
  EXPECT_EQ(after.evictions, before.evictions);
  EXPECT_EQ(after.cached_bytes, 55 * kBlock);
}

TEST(BufferCache, SizesThatKeepChangingDoNotGrowItBeyondThePeakInUse) {
  ReleaseCachedBuffers();
  const BufferCacheStats before = GetBufferCacheStats();
  // One buffer at a time, each of a size never asked for again (a shard per recording): the
  // cache used to keep every one of them (here 5,050 blocks, 331 MB) up to its 4 GiB limit.
  for (size_t i = 1; i <= 100; ++i) FreeBuffer(AllocateBuffer(i * kBlock), i * kBlock);
  const BufferCacheStats after = GetBufferCacheStats();
  EXPECT_EQ(after.hits, before.hits);
  EXPECT_LE(after.cached_bytes, 2 * after.peak_live_bytes);
  EXPECT_LE(after.peak_live_bytes, before.peak_live_bytes + 100 * kBlock);
  EXPECT_GE(after.evictions - before.evictions, 80u);  // the oldest sizes went back first
  ReleaseCachedBuffers();
  EXPECT_EQ(GetBufferCacheStats().cached_bytes, 0u);
}

}  // namespace
}  // namespace g2p
