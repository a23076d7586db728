#pragma once
// The model file: one LibTorch archive holding a format version, the model config JSON (its
// designer and attention kind included) and the weights. Version 1 (before the designers)
// loads as atom/msa, whose parameter names it shares. Anything that does not fit is an
// InputError naming the file (exit code 2).

#include <string>

#include "neural/policies/Policy.h"

namespace autowpt::neural {

inline constexpr std::int64_t kModelFormatVersion = 2;

/// Writes atomically (temporary file + rename).
void saveModel(Policy& policy, const std::string& path);
Policy loadModel(const std::string& path, torch::Device device);

}  // namespace autowpt::neural
