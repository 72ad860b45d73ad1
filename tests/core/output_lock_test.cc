// Output locks: a second writer is refused naming the holder; a waiting lock waits for the
// holder instead, and gets the lock once it is released; a released lock leaves no file behind,
// and a waiter whose lock file was removed under it holds a real lock afterwards.
#include "core/io/output_lock.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <thread>

namespace g2p {
namespace {

namespace fs = std::filesystem;

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / (name + "." + std::to_string(::getpid()))).string();
}

TEST(OutputLock, ASecondWriterIsRefusedNamingTheHolder) {
  const std::string out = TempPath("g2p_lock_refused");
  std::optional<OutputLock> held(OutputLock::File(out));
  try {
    OutputLock::File(out);
    FAIL() << "a second lock on " << out << " was granted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("another g2p is writing it (PID " + std::to_string(::getpid())),
              std::string::npos)
        << e.what();
  }
  held.reset();
  EXPECT_NO_THROW(OutputLock::File(out));  // released with its holder
  EXPECT_FALSE(fs::exists(out + ".lock")) << "a released lock left its file beside the output";
}

TEST(OutputLock, AFolderLockLeavesNothingInTheFolder) {
  const std::string dir = TempPath("g2p_lock_folder");
  {
    const OutputLock lock = OutputLock::Folder(dir);
    EXPECT_TRUE(fs::exists(fs::path(dir) / ".lock"));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(OutputLock, AWaitingLockWaitsForTheHolder) {
  const std::string out = TempPath("g2p_lock_waiting");
  std::optional<OutputLock> held(OutputLock::File(out));
  std::atomic<bool> got{false};
  std::thread waiter([&] {
    const OutputLock mine = OutputLock::FileWaiting(out);
    got = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_FALSE(got) << "FileWaiting took a lock that was held";
  held.reset();
  waiter.join();
  EXPECT_TRUE(got);
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

// The waiter opened the lock file before the holder released and removed it, so it was granted
// its lock on a file no longer at the path: it must take the lock again on the path's file, or a
// third writer would create a fresh file, lock it and write beside it.
TEST(OutputLock, AWaiterWhoseFileWasRemovedHoldsTheLiveLock) {
  const std::string out = TempPath("g2p_lock_removed");
  std::optional<OutputLock> held(OutputLock::File(out));
  std::atomic<bool> got{false}, release{false};
  std::thread waiter([&] {
    const OutputLock mine = OutputLock::FileWaiting(out);
    got = true;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the waiter is blocked in flock
  held.reset();
  while (!got) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(fs::exists(out + ".lock"));
  EXPECT_THROW(OutputLock::File(out), std::exception) << "a third writer got a lock the waiter holds";
  release = true;
  waiter.join();
  EXPECT_FALSE(fs::exists(out + ".lock"));
}

}  // namespace
}  // namespace g2p
