// Termination signals (see termination.h). The handler only writes the signal number to a pipe;
// a thread waiting on it does the rest outside signal context, where locking and printing are safe.
#include "core/io/termination.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <set>
#include <thread>

namespace g2p {
namespace {

std::mutex& Mutex() {
  static std::mutex m;
  return m;
}

std::set<std::string>& Registered() {  // under Mutex()
  static std::set<std::string> files;
  return files;
}

int& PipeWriteEnd() {
  static int fd = -1;
  return fd;
}

void OnSignal(int sig) {
  const unsigned char b = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t n = ::write(PipeWriteEnd(), &b, 1);
}

int RemoveLocked() {  // under Mutex()
  int removed = 0;
  for (const std::string& f : Registered()) removed += ::unlink(f.c_str()) == 0;
  Registered().clear();
  return removed;
}

}  // namespace

void RemoveOnTermination(const std::string& path) {
  const std::lock_guard<std::mutex> lock(Mutex());
  Registered().insert(path);
}

void ForgetOnTermination(const std::string& path) {
  const std::lock_guard<std::mutex> lock(Mutex());
  Registered().erase(path);
}

std::unique_lock<std::mutex> HoldOffTermination() {
  return std::unique_lock<std::mutex>(Mutex());
}

int RemoveRegisteredFiles() {
  const std::lock_guard<std::mutex> lock(Mutex());
  return RemoveLocked();
}

void HandleTerminationSignals(const std::string& program) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;  // signals keep their defaults
  PipeWriteEnd() = fds[1];
  std::thread([program, read_end = fds[0]] {
    unsigned char sig = 0;
    while (::read(read_end, &sig, 1) < 0 && errno == EINTR) {
    }
    const std::lock_guard<std::mutex> lock(Mutex());  // a rename under way finishes first
    const int removed = RemoveLocked();
    std::fprintf(stderr, "\n%s: stopped by %s; %d unfinished file%s removed; what was kept resumes on the next run\n",
                 program.c_str(), sig == SIGINT ? "SIGINT" : "SIGTERM", removed, removed == 1 ? "" : "s");
    std::fflush(stderr);
    ::_exit(128 + sig);
  }).detach();
  struct sigaction sa = {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGINT, &sa, nullptr);
}

}  // namespace g2p
