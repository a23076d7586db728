#pragma once
// The model file: one LibTorch archive holding a format version, the model config JSON and the
// weights. Anything that does not fit is an InputError naming the file (exit code 2).

#include <string>

#include "neural/AtomModel.h"

namespace autowpt::neural {

inline constexpr std::int64_t kModelFormatVersion = 1;

/// Writes atomically (temporary file + rename).
void saveModel(AtomModel& model, const std::string& path);
AtomModel loadModel(const std::string& path, torch::Device device);

}  // namespace autowpt::neural
