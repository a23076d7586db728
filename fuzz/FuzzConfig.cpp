// Harnesses of the model config (`model init --config`) and the training config (`train
// --config`) readers, chosen by AUTOWPT_FUZZ_FORMAT. Both are torch-free sources of the neural
// part; a config that reads must write and read back to the same config.

#include <cstdint>

#include "FuzzTarget.h"
#include "neural/ModelConfig.h"
#include "neural/training/TrainingConfig.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return autowpt::fuzz::refuseOnlyWithInputError(data, size, [](const std::string& text) {
#if AUTOWPT_FUZZ_FORMAT == 1
    const autowpt::neural::ModelConfig config = autowpt::neural::readModelConfig(text, "fuzz-model.json");
    if (!(autowpt::neural::readModelConfig(autowpt::neural::writeModelConfig(config), "again") == config)) std::abort();
#else
    const autowpt::neural::TrainingConfig config = autowpt::neural::readTrainingConfig(text, "fuzz-training.json");
    const std::string written = autowpt::neural::writeTrainingConfig(config);
    if (autowpt::neural::writeTrainingConfig(autowpt::neural::readTrainingConfig(written, "again")) != written) std::abort();
#endif
  });
}
