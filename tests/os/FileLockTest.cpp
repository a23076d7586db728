// The advisory lock of a run folder: a second holder is refused with the first's process id,
// and a crash releases it.

#include "os/FileLock.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>

#include "system/InputError.h"

namespace autowpt {
namespace {

std::string lockPath() {
  return (std::filesystem::temp_directory_path() / ("autowpt-lock-test-" + std::to_string(::getpid()))).string();
}

TEST(FileLock, ASecondHolderIsRefusedNamingTheFirst) {
  const std::string path = lockPath();
  {
    const os::FileLock first(path, "runs/a");
    try {
      const os::FileLock second(path, "runs/a");
      ADD_FAILURE() << "a second lock was granted";
    } catch (const InputError& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find("runs/a: is in use by another autowpt process (pid " + std::to_string(::getpid()) + ")"),
                std::string::npos)
          << what;
    }
  }
  const os::FileLock again(path, "runs/a");  // released with its holder
  std::filesystem::remove(path);
}

TEST(FileLock, TryLockGivesNothingWhileAnotherHoldsItAndTheLockAfter) {
  const std::string path = lockPath() + "-try";
  {
    const os::FileLock first(path, "runs/c");
    EXPECT_EQ(os::FileLock::tryLock(path, "runs/c"), nullptr);
  }
  const std::unique_ptr<os::FileLock> taken = os::FileLock::tryLock(path, "runs/c");
  ASSERT_NE(taken, nullptr);
  EXPECT_THROW(os::FileLock(path, "runs/c"), InputError);  // and it is held
  EXPECT_THROW(os::FileLock::tryLock("/nonexistent-dir/x.lock", "runs/d"), InputError);  // cannot be opened
  std::filesystem::remove(path);
}

TEST(FileLock, ACrashedHolderLeavesNoStaleLock) {
  const std::string path = lockPath() + "-crash";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const os::FileLock held(path, "runs/b");
    ::raise(SIGKILL);  // no destructor runs
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_NO_THROW(os::FileLock(path, "runs/b"));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace autowpt
