// This program started again as a child: its exit status comes back, and a child still running
// when its object goes is ended, not left behind.

#include "os/ChildProcess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

namespace autowpt {
namespace {

// The child side: this test binary run again with a filter naming this test, which does what
// the parent asks in AUTOWPT_CHILD (the child inherits the environment): "sleep" or "exit 3".
TEST(ChildProcess, DoesWhatItsParentAsks) {
  const char* ask = std::getenv("AUTOWPT_CHILD");
  if (ask == nullptr) GTEST_SKIP() << "only as a child of the tests below";
  if (std::string(ask) == "exit 3") std::_Exit(3);
  std::this_thread::sleep_for(std::chrono::seconds(60));
}

const std::vector<std::string> kChild = {"--gtest_filter=ChildProcess.DoesWhatItsParentAsks"};

TEST(ChildProcess, GivesTheChildsExitStatus) {
  ::setenv("AUTOWPT_CHILD", "exit 3", 1);
  os::ChildProcess child(kChild);
  ::unsetenv("AUTOWPT_CHILD");
  EXPECT_GT(child.pid(), 0);
  EXPECT_EQ(child.wait(), 3);
  EXPECT_EQ(child.wait(), 3);  // the same again, without a second waitpid
  os::ChildProcess none({"--gtest_filter=NoSuchTest.Anywhere"});
  EXPECT_EQ(none.wait(), 0);
}

TEST(ChildProcess, AChildStillRunningEndsWithItsObject) {
  ::setenv("AUTOWPT_CHILD", "sleep", 1);
  int pid = 0;
  const auto start = std::chrono::steady_clock::now();
  {
    os::ChildProcess sleeper(kChild);
    pid = sleeper.pid();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    EXPECT_EQ(::kill(pid, 0), 0);  // running
  }
  ::unsetenv("AUTOWPT_CHILD");
  EXPECT_NE(::kill(pid, 0), 0);  // ended and reaped
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

TEST(ChildProcess, EndWithParentSaysWhetherTheParentIsStillThere) {
  EXPECT_TRUE(os::endWithParent(static_cast<int>(::getppid())));
  EXPECT_FALSE(os::endWithParent(static_cast<int>(::getpid())));  // never its own parent
}

}  // namespace
}  // namespace autowpt
