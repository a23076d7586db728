#pragma once
// Reading a run's checkpoint.pt from outside the trainer (what it was trained with); the
// trainer writes and reads its own state in it (Trainer.cpp).

#include <string>

#include "neural/training/TrainingConfig.h"

namespace autowpt::neural {

/// The config stored in outDir/checkpoint.pt; InputError if there is none or it is unreadable.
TrainingConfig storedTrainingConfig(const std::string& outDir);
/// A checkpoint file's bytes (InputError if there is none).
std::string readCheckpointBytes(const std::string& path);
/// The config stored in a checkpoint's bytes; InputError naming `source` if they are not one.
TrainingConfig trainingConfigOfCheckpoint(const std::string& bytes, const std::string& source);

}  // namespace autowpt::neural
