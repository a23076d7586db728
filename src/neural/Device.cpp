#include "neural/Device.h"

#include "neural/TorchCompat.h"

#include "system/InputError.h"

// OpenBLAS's, when the BLAS alternative is OpenBLAS (weak: the reference BLAS has none).
extern "C" void openblas_set_num_threads(int threads) __attribute__((weak));

namespace autowpt::neural {

void useComputeThreads(int threads) {
  if (threads <= 0) return;
  torch::set_num_threads(threads);
  if (openblas_set_num_threads) openblas_set_num_threads(threads);
}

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

class QuietBetaNotices : public compat::FilteringWarningHandler {
 public:
  using FilteringWarningHandler::FilteringWarningHandler;

 protected:
  bool keep(const std::string& message) const override { return !isBetaNotice(message); }
};
}  // namespace

void quietBetaNotices() {
  static QuietBetaNotices handler(compat::warningHandler());
  compat::setWarningHandler(&handler);
}

}  // namespace autowpt::neural
