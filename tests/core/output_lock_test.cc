// Output locks: a second writer is refused naming the holder; a waiting lock waits for the
// holder instead, and gets the lock once it is released.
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
  fs::remove(out + ".lock");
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
  fs::remove(out + ".lock");
}

}  // namespace
}  // namespace g2p
