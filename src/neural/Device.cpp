#include "neural/Device.h"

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
