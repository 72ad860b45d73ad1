// Parallel loops on oneTBB, and the process-wide thread bound behind `g2p --threads N`.
//
// Work is split into chunks whose boundaries depend only on n and grain, never on the number
// of threads, so kernels that reduce per chunk and then sum chunks in order give bit-identical
// results for any --threads.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

namespace g2p {

// Calls body(begin, end) on the chunks [k*grain, min((k+1)*grain, n)), possibly in parallel.
void ParallelFor(int64_t n, int64_t grain, const std::function<void(int64_t, int64_t)>& body);

// Number of chunks ParallelFor(n, grain, ...) uses, for per-chunk partial results.
inline int64_t NumChunks(int64_t n, int64_t grain) {
  return grain <= 0 ? 1 : (n + grain - 1) / grain;
}

// Bounds the parallelism of the whole process while alive (threads <= 0: all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

int MaxThreads();  // the parallelism currently allowed (the process bound, and the task arena's)

}  // namespace g2p
