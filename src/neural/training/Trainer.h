#pragma once
// One training loop for every trainer (docs/training.md): per epoch a fresh experience pool from the
// generator, the trainer's updates (Adam, learning rates decayed per epoch, gradient norm
// clipped, non-finite losses skipped and counted), greedy validation on a fixed set, a log row
// and an atomic checkpoint (model, optimizers, baseline, config, epoch, RNG state), plus
// best.pt by validation energy. --resume continues bit for bit.
//
// Data-parallel (Distributed.h): every rank takes its shard of each global batch, the ranks'
// gradients are summed (each weighted by its share of the rows) before every optimiser step,
// and rank 0 alone validates and writes files. Every instance, and the samples drawn on it,
// come from a generator seeded by (seed, epoch, batch, instance), so which rank plans an
// instance changes nothing: W ranks draw what one process would, and a resume with another W
// continues the same stream.
//
// This file is the loop; its parts live beside it: an RL batch's loss (RlBatch.h), imitation's
// labels and loss (ImitationPool.h), the ranks' sums (Distributed.h), the log, progress and
// curves (TrainingReport.h), reading a checkpoint from outside (Checkpoint.h), a model's
// figures on a set of instances (Evaluation.h).

#include <torch/torch.h>

#include <chrono>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "neural/training/Baselines.h"
#include "neural/training/Checkpoint.h"
#include "neural/training/Distributed.h"
#include "neural/training/Evaluation.h"
#include "neural/training/ImitationPool.h"
#include "neural/training/TrainingReport.h"

namespace autowpt::neural {

class Trainer {
 public:
  /// Starts fresh in `outDir` (created), or with `resume` continues from outDir/checkpoint.pt
  /// (its stored config wins over `config`). `ranks`: the group of a data-parallel run (null:
  /// this process alone); it must outlive the trainer.
  Trainer(TrainingConfig config, std::string outDir, torch::Device device, bool resume, Communicator* ranks = nullptr);
  /// Trains the remaining epochs, at most `maxEpochs` of them this call (−1: all).
  void run(std::ostream& progress, int maxEpochs = -1);

  /// Trains to `epochs` in all (a resumed run extended, or cut short); InputError if fewer
  /// than the epochs already done. The run's config.json and next checkpoint record it.
  void extendTo(int epochs);

  Policy& model() { return actor_; }
  int epochsDone() const { return epoch_; }
  const TrainingConfig& config() const { return config_; }

 private:
  using Clock = std::chrono::steady_clock;
  /// One epoch's batches: each batch's loss (rlBatchLoss, or imitation's), summed over the
  /// ranks, clipped and stepped; non-finite steps skipped on every rank alike.
  EpochSummary trainEpoch(std::ostream& progress);
  void validate(EpochSummary& summary);
  /// Rank 0 after each epoch: validates, keeps best.pt / model.pt, logs and checkpoints.
  void validateAndSave(EpochSummary& summary, std::ostream& progress);
  /// stop_when_flat: whether the best validation is that share of the epochs done behind.
  bool validationIsFlat() const;
  int epochsSinceBestValidation() const;
  bool leader() const { return ranks_->rank() == 0; }
  void saveCheckpoint() const;
  void loadCheckpoint(const std::string& bytes);
  void startFrom(const std::string& modelPath);  ///< init_model: copy a trained model's weights
  void appendLog(const EpochSummary& summary) const;

  std::unique_ptr<Communicator> alone_;  ///< the identity group when none is given
  Communicator* ranks_;
  TrainingConfig config_;
  std::string outDir_;
  torch::Device device_;
  Policy actor_{nullptr};
  std::unique_ptr<torch::optim::Adam> actorOptimizer_;
  std::unique_ptr<Baseline> baseline_;
  std::unique_ptr<torch::optim::Adam> criticOptimizer_;
  Rng rng_;
  std::vector<Scenario> validation_;
  std::unique_ptr<ImitationPool> imitation_;  ///< imitation's labels; null for the RL trainers
  int epoch_ = 0;
  double bestValidation_ = INFINITY;     ///< the selection's criterion of best.pt's epoch
  std::vector<double> validationHistory_;  ///< every epoch's validation energy, for average5
};

}  // namespace autowpt::neural
