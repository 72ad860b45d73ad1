// A size-keyed cache of large, aligned buffers, bounded by twice the most ever in use at once.
#include "core/tensor/allocator.h"

#include <algorithm>
#include <list>
#include <mutex>
#include <new>
#include <unordered_map>
#include <vector>

namespace g2p {
namespace {

constexpr size_t kAlign = 64;
constexpr size_t kLarge = 64 << 10;             // below this, the system allocator is fine
constexpr size_t kGranule = 64 << 10;           // large sizes round up to this, so near sizes share
constexpr size_t kMaxCached = size_t(4) << 30;  // never hold more than 4 GiB idle
// Idle bytes per byte of the peak in use. A training step frees, by its end, buffers of sizes
// that were never in use together (forward temporaries, then backward ones): measured on every
// `g2p bench core` and `bench learners` training workload, their idle set is 1.1–1.3× the peak,
// so at 1× the cache evicted (and page-faulted back) 16–300 buffers per run, at 2× none.
constexpr size_t kIdlePerPeak = 2;

size_t Rounded(size_t bytes) {
  return bytes < kLarge ? bytes : (bytes + kGranule - 1) / kGranule * kGranule;
}

struct Idle {
  size_t size;
  void* p;
};

// Idle buffers, oldest first in `order`; `free` finds the newest of a size. The cache holds at
// most kIdlePerPeak × what was ever in use at once (`peak_live`): a loop that reuses its sizes
// finds them all again, and one whose sizes keep changing (a buffer per recording of its own
// length) cannot fill it with sizes no one asks for again — the oldest go back first.
struct Cache {
  std::mutex mu;
  std::list<Idle> order;
  std::unordered_map<size_t, std::vector<std::list<Idle>::iterator>> free;
  size_t live_bytes = 0, peak_live = 0;
  BufferCacheStats stats;
};

Cache& TheCache() {
  static Cache* cache = new Cache();  // never destroyed: tensors may outlive static destructors
  return *cache;
}

void* SystemAllocate(size_t bytes) {
  return ::operator new(bytes, std::align_val_t(kAlign));
}
void SystemFree(void* p) {
  ::operator delete(p, std::align_val_t(kAlign));
}

// Returns the oldest idle buffers to the system until at most `limit` bytes stay idle.
void EvictTo(Cache& c, size_t limit) {
  while (c.stats.cached_bytes > limit && !c.order.empty()) {
    const Idle oldest = c.order.front();
    const auto of_size = c.free.find(oldest.size);
    // Each size's list is in the order freed too, so the oldest of its size is at its front.
    of_size->second.erase(std::find(of_size->second.begin(), of_size->second.end(), c.order.begin()));
    if (of_size->second.empty()) c.free.erase(of_size);  // sizes never asked for again leave no entry
    c.order.pop_front();
    c.stats.cached_bytes -= oldest.size;
    ++c.stats.evictions;
    SystemFree(oldest.p);
  }
}

}  // namespace

void* AllocateBuffer(size_t bytes) {
  const size_t size = Rounded(bytes == 0 ? 1 : bytes);
  if (size < kLarge) return SystemAllocate(size);
  Cache& c = TheCache();
  {
    std::lock_guard<std::mutex> lock(c.mu);
    c.live_bytes += size;
    c.peak_live = std::max(c.peak_live, c.live_bytes);
    const auto it = c.free.find(size);
    if (it != c.free.end()) {  // an entry exists only while it holds a buffer
      const auto newest = it->second.back();
      void* p = newest->p;
      it->second.pop_back();
      if (it->second.empty()) c.free.erase(it);
      c.order.erase(newest);
      c.stats.cached_bytes -= size;
      ++c.stats.hits;
      return p;
    }
    ++c.stats.misses;
  }
  return SystemAllocate(size);
}

void FreeBuffer(void* p, size_t bytes) {
  const size_t size = Rounded(bytes == 0 ? 1 : bytes);
  if (size < kLarge) return SystemFree(p);
  Cache& c = TheCache();
  std::lock_guard<std::mutex> lock(c.mu);
  c.live_bytes -= size;
  c.free[size].push_back(c.order.insert(c.order.end(), Idle{size, p}));
  c.stats.cached_bytes += size;
  EvictTo(c, std::min(kMaxCached, kIdlePerPeak * c.peak_live));
}

BufferCacheStats GetBufferCacheStats() {
  Cache& c = TheCache();
  std::lock_guard<std::mutex> lock(c.mu);
  BufferCacheStats s = c.stats;
  s.peak_live_bytes = c.peak_live;
  return s;
}

void ReleaseCachedBuffers() {
  Cache& c = TheCache();
  std::lock_guard<std::mutex> lock(c.mu);
  for (const Idle& b : c.order) SystemFree(b.p);
  c.order.clear();
  c.free.clear();
  c.stats.cached_bytes = 0;
  c.peak_live = c.live_bytes;
}

}  // namespace g2p
