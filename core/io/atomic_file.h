// Atomic file replacement: write to a temporary sibling, then rename it over the target, so a
// killed run leaves either the old file or the new one, never half of one.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace g2p {

// Calls write(tmp_path), fsyncs it and renames tmp_path (PATH.tmp.PID) to path; on failure removes
// tmp_path and rethrows. Temps of PATH left by writers that died (their PID gone) are removed first.
void WriteAtomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

// The same in two steps, for a writer that streams into a file of its own (a video): the
// temporary sibling PATH.tmp.PID + extension (stale ones of dead writers removed first), then, when
// it is complete, fsync and rename over PATH (the temporary removed if either fails).
std::string TemporaryFor(const std::string& path, const std::string& extension = "");
void MoveIntoPlace(const std::string& tmp, const std::string& path);

// The file's data on disk before a rename makes it visible: otherwise a power cut can leave the
// new name pointing at an empty file (ext4's delayed allocation). Throws naming the file.
void SyncFile(const std::string& path);

// Writes `text` as the whole file, atomically; a failed write (a full disk) is an error naming it.
void WriteTextAtomically(const std::string& path, const std::string& text);

// No command writes over its input. Throws naming both when one of `outputs` (files a command is
// about to write) is one of `inputs` (files or folders it reads), or lies inside an input folder
// (a checkpoint written into the feature cache it trains on). Paths that do not exist yet cannot
// be an input, so only existing ones are compared, by identity (fs::equivalent: links and
// relative spellings count).
void RefuseOverwritingInputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs);

// An input given twice (the same file under two spellings, or a shell glob that overlaps another)
// would count twice in a statistic or a training set: throws naming both spellings.
void RefuseRepeatedInputs(const std::vector<std::string>& inputs);

}  // namespace g2p
