// A size-keyed cache of large, aligned buffers.
#include "core/tensor/allocator.h"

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

size_t Rounded(size_t bytes) {
  return bytes < kLarge ? bytes : (bytes + kGranule - 1) / kGranule * kGranule;
}

struct Cache {
  std::mutex mu;
  std::unordered_map<size_t, std::vector<void*>> free;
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

}  // namespace

void* AllocateBuffer(size_t bytes) {
  const size_t size = Rounded(bytes == 0 ? 1 : bytes);
  if (size < kLarge) return SystemAllocate(size);
  Cache& c = TheCache();
  {
    std::lock_guard<std::mutex> lock(c.mu);
    auto it = c.free.find(size);
    if (it != c.free.end() && !it->second.empty()) {
      void* p = it->second.back();
      it->second.pop_back();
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
  {
    std::lock_guard<std::mutex> lock(c.mu);
    if (c.stats.cached_bytes + size <= kMaxCached) {
      c.free[size].push_back(p);
      c.stats.cached_bytes += size;
      return;
    }
  }
  SystemFree(p);
}

BufferCacheStats GetBufferCacheStats() {
  Cache& c = TheCache();
  std::lock_guard<std::mutex> lock(c.mu);
  return c.stats;
}

void ReleaseCachedBuffers() {
  Cache& c = TheCache();
  std::lock_guard<std::mutex> lock(c.mu);
  for (auto& [size, list] : c.free)
    for (void* p : list) SystemFree(p);
  c.free.clear();
  c.stats.cached_bytes = 0;
}

}  // namespace g2p
