// Atomic file replacement via a temporary sibling and rename(2).
#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>

#include "core/io/termination.h"
#include "core/util/check.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

// A writer killed between write and rename leaves NAME.tmp.PID behind; once that PID is gone the
// file is garbage (its owner can never finish it). The first atomic write of a process into a
// folder removes every such temporary there; a live PID's is left alone (another process may be
// writing it). Later writes into the same folder skip the listing, so writing n files into a
// folder costs one listing, not n (a feature cache of thousands of shards, say).
void RemoveStaleTemps(const std::string& path) {
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  {
    std::error_code ec;
    const fs::path key = fs::weakly_canonical(dir, ec);
    const std::lock_guard<std::mutex> lock(mutex);
    if (!cleaned.insert(ec ? dir.string() : key.string()).second) return;
  }
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const size_t at = name.rfind(".tmp.");
    if (at == std::string::npos) continue;
    // NAME.tmp.PID, or NAME.tmp.PID.EXT where a writer needs the extension (a video's container).
    const size_t stop = name.find('.', at + 5);
    const std::string pid = name.substr(at + 5, stop == std::string::npos ? std::string::npos : stop - at - 5);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const long n = std::strtol(pid.c_str(), nullptr, 10);
    std::error_code ignore;
    if (n != ::getpid() && ::kill(static_cast<pid_t>(n), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ignore);
  }
}

}  // namespace

void SyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;  // nothing there to sync
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) G2P_FAIL(path, ": fsync failed (disk full or I/O error?)");
}

std::string TemporaryFor(const std::string& path, const std::string& extension) {
  RemoveStaleTemps(path);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + extension;
  RemoveOnTermination(tmp);  // a signal before MoveIntoPlace removes it: nobody could finish it
  return tmp;
}

void MoveIntoPlace(const std::string& tmp, const std::string& path) {
  try {
    SyncFile(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  {
    const std::unique_lock<std::mutex> hold = HoldOffTermination();  // the rename is never cut short
    std::filesystem::rename(tmp, path, ec);
  }
  ForgetOnTermination(tmp);  // a signal before this finds nothing left at tmp to remove
  if (ec) {
    std::remove(tmp.c_str());
    G2P_FAIL(path, ": cannot move the finished file into place: ", ec.message());
  }
}

void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = TemporaryFor(path);
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    ForgetOnTermination(tmp);
    throw;
  }
  MoveIntoPlace(tmp, path);
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) G2P_FAIL(path, ": cannot write (", text.size(), " bytes)");
  });
}

}  // namespace g2p

namespace g2p {

void RefuseOverwritingInputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const std::string& out : outputs) {
    const fs::path parent = fs::absolute(fs::path(out)).parent_path();
    for (const std::string& in : inputs) {
      if (!fs::exists(in, ec)) continue;
      if (fs::exists(out, ec) && fs::equivalent(out, in, ec))
        G2P_FAIL(out, " is also an input (", in, "): refusing to write over it; name another output");
      if (fs::is_directory(in, ec))
        for (fs::path p = parent; !p.empty() && p != p.root_path(); p = p.parent_path())
          if (fs::exists(p, ec) && fs::equivalent(p, in, ec))
            G2P_FAIL(out, " lies inside the input folder ", in, ": refusing to write into it; name another output");
    }
  }
}

void RefuseRepeatedInputs(const std::vector<std::string>& inputs) {
  std::error_code ec;
  for (size_t i = 0; i < inputs.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (inputs[i] == inputs[j] || std::filesystem::equivalent(inputs[i], inputs[j], ec))
        G2P_FAIL(inputs[i], " is given twice (also as ", inputs[j], "): it would count twice");
}

}  // namespace g2p
