#include "os/ChildProcess.h"

#include <signal.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

extern char** environ;

namespace autowpt::os {

ChildProcess::ChildProcess(const std::vector<std::string>& arguments) {
  // argv[0] names the program as ps shows it; the file run is this process's own (even if its
  // path was replaced since, as by a rebuild), so parent and child run the same code.
  std::error_code ec;
  std::vector<std::string> argv = {std::filesystem::read_symlink("/proc/self/exe", ec).filename().string()};
  if (argv[0].empty()) argv[0] = "autowpt";
  argv.insert(argv.end(), arguments.begin(), arguments.end());
  std::vector<char*> pointers;
  for (std::string& a : argv) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  pid_t pid = -1;
  // posix_spawn, not fork: LibTorch's threads make anything but exec unsafe in a forked child.
  const int error = ::posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, pointers.data(), environ);
  if (error != 0) throw std::runtime_error(std::string("cannot start a child process: ") + std::strerror(error));
  pid_ = pid;
}

ChildProcess::~ChildProcess() {
  if (pid_ <= 0 || waited_) return;
  ::kill(pid_, SIGTERM);
  wait();
}

int ChildProcess::wait() {
  if (waited_) return status_;
  int raw = 0;
  while (::waitpid(pid_, &raw, 0) < 0)
    if (errno != EINTR) {
      waited_ = true;
      return status_ = 128;
    }
  waited_ = true;
  status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : WIFSIGNALED(raw) ? 128 + WTERMSIG(raw) : 128;
  return status_;
}

bool endWithParent(int parentPid) {
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  // The parent may have ended before the line above: then this process was adopted already.
  return ::getppid() == parentPid;
}

}  // namespace autowpt::os
