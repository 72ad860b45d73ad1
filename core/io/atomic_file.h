// Atomic file replacement: write to a temporary sibling, then rename it over the target, so a
// killed run leaves either the old file or the new one, never half of one.
#pragma once

#include <functional>
#include <string>

namespace g2p {

// Calls write(tmp_path) and renames tmp_path to path; on failure removes tmp_path and rethrows.
void WriteAtomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

// Writes `text` as the whole file, atomically; a failed write (a full disk) is an error naming it.
void WriteTextAtomically(const std::string& path, const std::string& text);

}  // namespace g2p
