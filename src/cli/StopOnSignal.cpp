#include "cli/StopOnSignal.h"

#include <signal.h>

namespace autowpt::cli {

namespace {

std::atomic<bool> stopRequested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the handler may only touch lock-free atomics");

/// The first signal asks the search to stop; the second restores the default and re-raises it.
void onSignal(int signal) {
  if (stopRequested.exchange(true)) {
    ::signal(signal, SIG_DFL);
    ::raise(signal);
  }
}

void install(int signal, struct sigaction& previous) {
  ::sigaction(signal, nullptr, &previous);
  if (previous.sa_handler == SIG_IGN) return;  // nohup: stays ignored
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  ::sigaction(signal, &action, nullptr);
}

}  // namespace

StopOnSignal::StopOnSignal() {
  stopRequested = false;
  install(SIGINT, previousInterrupt_);
  install(SIGTERM, previousTerminate_);
}

StopOnSignal::~StopOnSignal() {
  ::sigaction(SIGINT, &previousInterrupt_, nullptr);
  ::sigaction(SIGTERM, &previousTerminate_, nullptr);
}

const std::atomic<bool>& StopOnSignal::flag() const { return stopRequested; }

}  // namespace autowpt::cli
