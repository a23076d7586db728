#pragma once
// The compute device a command names (--device cpu|cuda).

#include <torch/torch.h>

#include <string>

namespace autowpt::neural {

/// cpu, or cuda when this LibTorch and machine have it; InputError naming --device otherwise.
torch::Device deviceByName(const std::string& name);

/// Drops LibTorch's "is in beta" notices from stderr (once per process; other warnings pass).
void quietBetaNotices();

}  // namespace autowpt::neural
