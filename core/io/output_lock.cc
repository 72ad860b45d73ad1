// flock(2)-based output locks; the holder's PID is written into the lock file for the message.
#include "core/io/output_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>

#include "core/io/termination.h"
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

namespace {

// Whether fd is still the file at path: a releasing holder removes the file after a locker opened
// it, and that locker's lock is then on a file no one else will ever open.
bool IsStillAt(int fd, const std::string& path) {
  struct stat open_file = {};
  struct stat at_path = {};
  return ::fstat(fd, &open_file) == 0 && ::stat(path.c_str(), &at_path) == 0 && open_file.st_dev == at_path.st_dev &&
         open_file.st_ino == at_path.st_ino;
}

}  // namespace

OutputLock::OutputLock(const std::string& lock_path, const std::string& output, bool wait) : path_(lock_path) {
  for (;;) {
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
    if (IsStillAt(fd_, lock_path)) break;
    ::close(fd_);  // the holder released and removed it between our open and our lock: again
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size()))
    G2P_FAIL(lock_path, ": cannot write the holder's PID");
  RemoveOnTermination(path_);  // as the destructor would: a stopped run leaves no lock file behind
}

OutputLock::OutputLock(OutputLock&& other) noexcept : path_(std::move(other.path_)), fd_(other.fd_) {
  other.fd_ = -1;
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  {
    const std::unique_lock<std::mutex> hold = HoldOffTermination();
    ::unlink(path_.c_str());  // while still holding it: a locker that opened it will see it gone
  }
  ForgetOnTermination(path_);
  ::close(fd_);
}

}  // namespace g2p
