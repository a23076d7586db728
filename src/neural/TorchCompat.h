#pragma once
// Where LibTorch 1.13 (Debian 12) and the 2.x API (PyTorch's own builds, CUDA included) differ,
// in one place. Everything else in the neural library builds against both unchanged
// (scripts/cuda-check.sh builds against a 2.x LibTorch; Debian's is 1.13).

#include <torch/torch.h>
#include <torch/version.h>

#include <string>

namespace c10d {
#if TORCH_VERSION_MAJOR >= 2
class Backend;
#else
class ProcessGroup;
#endif
}  // namespace c10d

namespace autowpt::neural::compat {

/// What a c10d Gloo or NCCL group is (2.x: a Backend under the ProcessGroup; 1.13: the group).
#if TORCH_VERSION_MAJOR >= 2
using CollectiveBackend = c10d::Backend;
#else
using CollectiveBackend = c10d::ProcessGroup;
#endif

/// LibTorch's handler of warnings (TORCH_WARN), and replacing it.
inline c10::WarningHandler* warningHandler() {
#if TORCH_VERSION_MAJOR >= 2
  return c10::WarningUtils::get_warning_handler();
#else
  return c10::Warning::get_warning_handler();
#endif
}
inline void setWarningHandler(c10::WarningHandler* handler) {
#if TORCH_VERSION_MAJOR >= 2
  c10::WarningUtils::set_warning_handler(handler);
#else
  c10::Warning::set_warning_handler(handler);
#endif
}

/// A warning handler that passes on to `next` the warnings whose message `keep` accepts.
class FilteringWarningHandler : public c10::WarningHandler {
 public:
  explicit FilteringWarningHandler(c10::WarningHandler* next) : next_(next) {}
#if TORCH_VERSION_MAJOR >= 2
  void process(const c10::Warning& warning) override {
    if (keep(warning.msg())) next_->process(warning);
  }
#else
  void process(const c10::SourceLocation& where, const std::string& message, const bool verbatim) override {
    if (keep(message)) next_->process(where, message, verbatim);
  }
#endif

 protected:
  virtual bool keep(const std::string& message) const = 0;

 private:
  c10::WarningHandler* next_;
};

}  // namespace autowpt::neural::compat
