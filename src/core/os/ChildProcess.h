#pragma once
// This program started again as a child process with other arguments, and waited for: how one
// command spreads independent work over several processes (experiment --jobs), each with its own
// LibTorch state and random streams, so that what each computes is what one process would.

#include <string>
#include <vector>

namespace autowpt::os {

class ChildProcess {
 public:
  /// Starts the running executable (/proc/self/exe) with `arguments` (without the program name),
  /// sharing this process's standard streams and environment. Throws std::runtime_error when it
  /// cannot start.
  explicit ChildProcess(const std::vector<std::string>& arguments);
  /// A child still running is sent SIGTERM and waited for: none outlives the object.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  int pid() const { return pid_; }
  /// Waits for the child to end: its exit status, or 128 + the signal that ended it.
  int wait();

 private:
  int pid_ = -1;
  bool waited_ = false;
  int status_ = 0;
};

/// Called first by a child of `parentPid`: the child is sent SIGTERM when that parent ends,
/// however it ends (kill -9 included). Linux ties this to the parent's thread that started the
/// child, so start children from a thread that lives as long as they should (the main one).
/// False when the parent has already gone (the child should stop).
bool endWithParent(int parentPid);

}  // namespace autowpt::os
