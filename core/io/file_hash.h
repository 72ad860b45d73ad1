// A file's identity by content (HashBytes over its bytes), so a resumed run or a cache checks
// that its inputs are the same data, wherever the files have moved.
#pragma once

#include <string>

namespace g2p {

std::string FileContentHash(const std::string& path);  // 16 hex digits; throws naming the file

}  // namespace g2p
