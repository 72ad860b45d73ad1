// One writer per output. Two runs into the same output would interleave their logs and lose one
// result, both exiting 0: each command takes an exclusive flock(2) on a lock file beside its output
// for its whole run, and a second writer is refused, naming the holder's PID. The kernel releases
// the lock when its holder dies (even by kill -9), so a stale lock file never blocks anyone. A
// holder removes its lock file when it releases it, so none is left beside the outputs; a locker
// that got the lock on a file removed meanwhile sees the path name another file, and tries again.
#pragma once

#include <string>

namespace g2p {

class OutputLock {
 public:
  // Locks `output` (a file: OUTPUT.lock beside it; a folder: FOLDER/.lock inside it, the folder
  // made if missing). Throws naming the output and the PID holding it.
  static OutputLock File(const std::string& output);
  static OutputLock Folder(const std::string& output);
  // Waits for `output`'s lock (OUTPUT.lock) instead of refusing: for a short update of a file
  // several processes append to (a store's journal), not for a whole run.
  static OutputLock FileWaiting(const std::string& output);

  OutputLock(OutputLock&& other) noexcept;
  OutputLock& operator=(OutputLock&&) = delete;
  OutputLock(const OutputLock&) = delete;
  ~OutputLock();

 private:
  OutputLock(const std::string& lock_path, const std::string& output, bool wait = false);
  std::string path_;  // the lock file, removed on release
  int fd_ = -1;
};

}  // namespace g2p
