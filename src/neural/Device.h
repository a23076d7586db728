#pragma once
// The compute device a command names (--device cpu|cuda).

#include <torch/torch.h>

#include <string>

namespace autowpt::neural {

/// cpu, or cuda when this LibTorch and machine have it; InputError naming --device otherwise.
torch::Device deviceByName(const std::string& name);

}  // namespace autowpt::neural
