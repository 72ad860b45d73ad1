// flock(2)-based output locks; the holder's PID is written into the lock file for the message.
#include "core/io/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>

#include "core/util/check.h"

namespace g2p {

namespace fs = std::filesystem;

OutputLock OutputLock::File(const std::string& output) {
  const fs::path parent = fs::path(output).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  return OutputLock(output + ".lock", output);
}

OutputLock OutputLock::FileWaiting(const std::string& output) {
  const fs::path parent = fs::path(output).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  return OutputLock(output + ".lock", output, true);
}

OutputLock OutputLock::Folder(const std::string& output) {
  fs::create_directories(output);
  return OutputLock((fs::path(output) / ".lock").string(), output);
}

OutputLock::OutputLock(const std::string& lock_path, const std::string& output, bool wait) {
  fd_ = ::open(lock_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ < 0) G2P_FAIL(lock_path, ": cannot open the lock of ", output);
  int locked = -1;
  while ((locked = ::flock(fd_, wait ? LOCK_EX : LOCK_EX | LOCK_NB)) != 0 && wait && errno == EINTR) {
  }
  if (locked != 0) {
    char pid[32] = {};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    ::close(fd_);
    fd_ = -1;
    G2P_FAIL(output, ": another g2p is writing it (PID ", n > 0 ? std::string(pid, n) : std::string("unknown"),
             ", holding ", lock_path, "); wait for it to finish or name another output");
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
    G2P_FAIL(lock_path, ": cannot write the holder's PID");
}

OutputLock::OutputLock(OutputLock&& other) noexcept : fd_(other.fd_) {
  other.fd_ = -1;
}

OutputLock::~OutputLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace g2p
