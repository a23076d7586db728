#pragma once
// A progress line on stderr for a long plan: after 2 s it shows what is running and for how
// long, updated twice a second, and is erased when the work ends. Only on a terminal (or with
// AUTOWPT_PROGRESS=always), so that redirected output and pipes stay clean.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace autowpt::cli {

class ProgressLine {
 public:
  explicit ProgressLine(std::string what);
  ~ProgressLine();  ///< stops and erases the line
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Throws InputError unless AUTOWPT_PROGRESS is unset, empty, always, never or auto.
  static void checkSetting();
  /// Whether a progress line would be shown here (stderr a terminal, or AUTOWPT_PROGRESS=always).
  static bool wanted();

 private:
  void run();

  std::string what_;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false, shown_ = false;
  std::thread thread_;
};

}  // namespace autowpt::cli
