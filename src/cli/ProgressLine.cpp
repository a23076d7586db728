#include "cli/ProgressLine.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "system/InputError.h"

namespace autowpt::cli {

void ProgressLine::checkSetting() {
  const char* mode = std::getenv("AUTOWPT_PROGRESS");
  if (!mode || !*mode || std::strcmp(mode, "always") == 0 || std::strcmp(mode, "never") == 0 || std::strcmp(mode, "auto") == 0) return;
  throw InputError("AUTOWPT_PROGRESS", "", mode, "must be always, never or auto (a line when stderr is a terminal)");
}

bool ProgressLine::wanted() {
  const char* mode = std::getenv("AUTOWPT_PROGRESS");
  if (mode && std::strcmp(mode, "always") == 0) return true;
  if (mode && std::strcmp(mode, "never") == 0) return false;
  return ::isatty(STDERR_FILENO) == 1;
}

ProgressLine::ProgressLine(std::string what) : what_(std::move(what)), start_(std::chrono::steady_clock::now()) {
  if (wanted()) thread_ = std::thread([this] { run(); });
}

ProgressLine::~ProgressLine() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  if (shown_) std::fputs("\r\033[K", stderr);  // erase the line: the result line follows
  std::fflush(stderr);
}

void ProgressLine::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  // Nothing for the first 2 s: a quick plan shows no line at all.
  if (wake_.wait_until(lock, start_ + std::chrono::seconds(2), [this] { return stop_; })) return;
  while (!stop_) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::fputs(fmt::format("\r\033[K{} … {:.1f} s", what_, elapsed).c_str(), stderr);
    std::fflush(stderr);
    shown_ = true;
    wake_.wait_for(lock, std::chrono::milliseconds(500), [this] { return stop_; });
  }
}

}  // namespace autowpt::cli
