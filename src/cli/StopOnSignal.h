#pragma once
// While one lives, SIGINT and SIGTERM do not end the process: the first one sets flag(), which
// the search reads, so that planning ends with the best plan so far (verified and written as
// usual); a second one ends the process as the signal would have. Signals the caller ignores
// (nohup) stay ignored. The previous handlers come back when it goes.

#include <atomic>
#include <csignal>

namespace autowpt::cli {

class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  const std::atomic<bool>& flag() const;

 private:
  struct sigaction previousInterrupt_ {};
  struct sigaction previousTerminate_ {};
};

}  // namespace autowpt::cli
