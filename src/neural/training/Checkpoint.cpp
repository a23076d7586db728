#include "neural/training/Checkpoint.h"

#include <torch/torch.h>

#include <filesystem>

#include "io/FileText.h"
#include "system/InputError.h"

namespace autowpt::neural {

std::string readCheckpointBytes(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, "", "", "does not exist: nothing to resume");
  return io::readTextFile(path);
}

TrainingConfig trainingConfigOfCheckpoint(const std::string& bytes, const std::string& source) {
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(bytes.data(), bytes.size(), torch::kCPU);
  } catch (const c10::Error& e) {
    throw InputError(source, "", "", std::string("is not a readable checkpoint (") + e.what_without_backtrace() + ")");
  }
  c10::IValue stored;
  if (!archive.try_read("training.config", stored) || !stored.isString()) throw InputError(source, "training.config", "", "is missing");
  return readTrainingConfig(stored.toStringRef(), source + " (config)");
}

TrainingConfig storedTrainingConfig(const std::string& outDir) {
  const std::string checkpoint = outDir + "/checkpoint.pt";
  return trainingConfigOfCheckpoint(readCheckpointBytes(checkpoint), checkpoint);
}

}  // namespace autowpt::neural
