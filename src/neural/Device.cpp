#include "neural/Device.h"

#include <torch/version.h>

#include "system/InputError.h"

namespace autowpt::neural {

torch::Device deviceByName(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name == "cuda") {
    if (!torch::cuda::is_available()) throw InputError("--device", "", name, "is not available (no CUDA device or a CPU-only LibTorch)");
    return torch::kCUDA;
  }
  throw InputError("--device", "", name, "must be cpu or cuda");
}

}  // namespace autowpt::neural

namespace autowpt::neural {

namespace {
/// LibTorch's "… is in beta" notices (scatter_reduce in max pooling) say nothing a user of
/// autowpt can act on; every other warning goes to LibTorch's own handler as before.
bool isBetaNotice(const std::string& message) { return message.find("is in beta") != std::string::npos; }

#if TORCH_VERSION_MAJOR >= 2
class QuietBetaNotices : public c10::WarningHandler {
 public:
  explicit QuietBetaNotices(c10::WarningHandler* next) : next_(next) {}
  void process(const c10::Warning& warning) override {
    if (!isBetaNotice(warning.msg())) next_->process(warning);
  }

 private:
  c10::WarningHandler* next_;
};
#else
class QuietBetaNotices : public c10::WarningHandler {
 public:
  explicit QuietBetaNotices(c10::WarningHandler* next) : next_(next) {}
  void process(const c10::SourceLocation& where, const std::string& message, const bool verbatim) override {
    if (!isBetaNotice(message)) next_->process(where, message, verbatim);
  }

 private:
  c10::WarningHandler* next_;
};
#endif
}  // namespace

void quietBetaNotices() {
  static QuietBetaNotices handler(c10::Warning::get_warning_handler());
  c10::Warning::set_warning_handler(&handler);
}

}  // namespace autowpt::neural
