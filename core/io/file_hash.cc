// Content hashes of files, read in 1 MiB chunks.
#include "core/io/file_hash.h"

#include <fstream>
#include <vector>

#include "core/util/check.h"
#include "core/util/hash.h"

namespace g2p {

std::string FileContentHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) G2P_FAIL(path, ": cannot be read to hash its content");
  std::vector<char> buf(1 << 20);
  uint64_t h = kFnvOffset;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h = HashBytes(buf.data(), static_cast<size_t>(in.gcount()), h);
  }
  return Hex64(h);
}

}  // namespace g2p
