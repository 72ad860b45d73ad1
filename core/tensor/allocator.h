// Buffer allocation for tensors. Large buffers are recycled through a cache instead of going
// back to the OS: glibc maps each large block fresh and unmaps it on free, so every training
// step paid a page fault per 4 KiB of activations (measured: ~30% of the heads benchmark's CPU
// time in the kernel). Small buffers go straight to the aligned operator new. Idle buffers never
// exceed twice the most bytes ever in use at once (nor 4 GiB): the oldest are returned first.
#pragma once

#include <cstddef>

namespace g2p {

void* AllocateBuffer(size_t bytes);      // 64-byte aligned, uninitialised
void FreeBuffer(void* p, size_t bytes);  // bytes as given to AllocateBuffer

struct BufferCacheStats {
  size_t cached_bytes = 0, hits = 0, misses = 0, evictions = 0;
  size_t peak_live_bytes = 0;  // the most large-buffer bytes in use at once: twice it bounds the idle
};
BufferCacheStats GetBufferCacheStats();
// Returns every cached buffer to the system and restarts the peak from what is in use now.
void ReleaseCachedBuffers();

}  // namespace g2p
