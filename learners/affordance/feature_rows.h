// The features of a cache's rows, [N, C, 16, 16], read from its shards on demand: training
// gathers a batch of rows with one positioned read (pread) per row, so a cache far larger than
// memory trains with memory flat in its size (the page cache, not the process, holds what was
// read). Or held in memory, for small data made in a program (tests).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/tensor/tensor.h"

namespace g2p::affordance {

class FeatureRows {
 public:
  FeatureRows() = default;
  explicit FeatureRows(Tensor all);  // [N, C, 16, 16] in memory

  // A shard: a float32 or float16 .npy file of `rows` rows (ReadNpyLayout-checked), whose
  // contents were verified finite and hashed by the caller; added in row order.
  struct Shard {
    std::string path;
    int64_t rows = 0;
    bool half = false;
    size_t data_offset = 0;
  };
  static FeatureRows FromShards(const std::vector<Shard>& shards, int64_t channels, int64_t grid,
                                uint64_t content_hash);

  int64_t rows() const { return rows_; }
  int64_t channels() const { return channels_; }
  int64_t grid() const { return grid_; }
  // [n, C, grid, grid] float32 copies of the rows, in the order given.
  Tensor Gather(const std::vector<int64_t>& rows) const;
  // HashBytes of all rows as float32, in order: the data's identity (resume checks).
  uint64_t content_hash() const { return content_hash_; }

 private:
  struct Files;  // open shard files, shared by copies
  Tensor memory_;
  std::shared_ptr<const Files> files_;
  int64_t rows_ = 0, channels_ = 0, grid_ = 16;
  uint64_t content_hash_ = 0;
};

}  // namespace g2p::affordance
