#pragma once
// One batch of an RL trainer (reinforce, ac, a2c, tenma, pomo): the batch's instances from the
// run's streams, each encoded once and decoded K times without gradients (samples, or multi-start
// from K IoTDs), the decodes replayed with gradients, the baseline's advantage and losses.

#include <torch/torch.h>

#include "neural/training/Baselines.h"
#include "neural/training/Distributed.h"
#include "neural/training/TrainingConfig.h"

namespace autowpt::neural {

struct RlBatch {
  Policy& actor;
  Baseline& baseline;
  const TrainingConfig& config;
  Communicator& ranks;  ///< reinforce's moving average follows the global batch's mean reward
  torch::Device device;
  int epoch = 0;        ///< epochs done before this one
  int batchIndex = 0;   ///< in the epoch
  int first = 0, last = 0;  ///< instances [first, last) of the global batch: this rank's shard
};

/// The batch's baseline output (actor and critic losses, with their graphs); `reward` gets the
/// (rows,) rewards the log reports.
BaselineOutput rlBatchLoss(const RlBatch& batch, torch::Tensor& reward);

}  // namespace autowpt::neural
