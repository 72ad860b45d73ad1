// Feature rows in memory or read from shards with pread.
#include "learners/affordance/feature_rows.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/io/half.h"
#include "core/util/check.h"
#include "core/util/hash.h"

namespace g2p::affordance {

struct FeatureRows::Files {
  std::vector<Shard> shards;
  std::vector<int> fds;
  std::vector<int64_t> first;  // each shard's first row
  ~Files() {
    for (int fd : fds) ::close(fd);
  }
};

FeatureRows::FeatureRows(Tensor all) : memory_(all.Contiguous()) {
  G2P_CHECK(memory_.dim() == 4, "features are [N, C, grid, grid]", ToString(memory_.shape()));
  rows_ = memory_.size(0), channels_ = memory_.size(1), grid_ = memory_.size(2);
  content_hash_ = HashBytes(memory_.data(), static_cast<size_t>(memory_.numel()) * sizeof(float));
}

FeatureRows FeatureRows::FromShards(const std::vector<Shard>& shards, int64_t channels, int64_t grid,
                                    uint64_t content_hash) {
  auto files = std::make_shared<Files>();
  FeatureRows out;
  for (const Shard& s : shards) {
    const int fd = ::open(s.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) G2P_FAIL(s.path, ": cannot open (", std::strerror(errno), ")");
    files->fds.push_back(fd);
    files->shards.push_back(s);
    files->first.push_back(out.rows_);
    out.rows_ += s.rows;
  }
  out.files_ = std::move(files);
  out.channels_ = channels, out.grid_ = grid, out.content_hash_ = content_hash;
  return out;
}

Tensor FeatureRows::Gather(const std::vector<int64_t>& rows) const {
  const int64_t per = channels_ * grid_ * grid_;
  Tensor out = Tensor::Empty({static_cast<int64_t>(rows.size()), channels_, grid_, grid_});
  std::vector<uint16_t> half;
  for (size_t i = 0; i < rows.size(); ++i) {
    const int64_t r = rows[i];
    G2P_CHECK(r >= 0 && r < rows_, "feature row in range", r, rows_);
    float* dst = out.data() + static_cast<int64_t>(i) * per;
    if (!files_) {
      std::copy_n(memory_.data() + r * per, per, dst);
      continue;
    }
    const size_t k =
        static_cast<size_t>(std::upper_bound(files_->first.begin(), files_->first.end(), r) - files_->first.begin()) -
        1;
    const Shard& s = files_->shards[k];
    const size_t item = s.half ? 2 : 4, bytes = static_cast<size_t>(per) * item;
    void* buffer = dst;
    if (s.half) {
      half.resize(static_cast<size_t>(per));
      buffer = half.data();
    }
    const off_t at = static_cast<off_t>(s.data_offset + static_cast<size_t>(r - files_->first[k]) * bytes);
    for (size_t done = 0; done < bytes;) {  // pread may return short
      const ssize_t n = ::pread(files_->fds[k], static_cast<char*>(buffer) + done, bytes - done, at + done);
      if (n <= 0)
        G2P_FAIL(s.path, ": cannot read row ", r - files_->first[k], " (", n < 0 ? std::strerror(errno) : "end of file",
                 "; changed since it was opened?)");
      done += static_cast<size_t>(n);
    }
    if (s.half)
      for (int64_t j = 0; j < per; ++j) dst[j] = HalfToFloat(half[static_cast<size_t>(j)]);
  }
  return out;
}

}  // namespace g2p::affordance
