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

#include <torch/torch.h>

#include <chrono>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "neural/training/Baselines.h"
#include "neural/training/Distributed.h"
#include "neural/training/Imitation.h"

namespace autowpt::neural {

struct EpochSummary {
  int epoch = 0;
  double seconds = 0.0;
  double actorLr = 0.0;
  double meanReward = 0.0;
  double meanBaseline = 0.0;
  double actorLoss = 0.0;
  double criticLoss = 0.0;
  double gradNorm = 0.0;
  int skippedSteps = 0;
  double validationEnergyJ = 0.0;
  double validationUavs = 0.0;
  double heldoutLoss = 0.0;  ///< imitation with heldout_labels: their cross-entropy per IoTD step
};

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
  EpochSummary trainEpoch(std::ostream& progress);
  /// One batch of `size` instances: the RL trainers' sampled plans and baseline loss, or
  /// imitation's cross-entropy of the teacher's tours; `reward` gets what the log reports.
  /// Instances [first, last) of global batch `batchIndex`: this rank's shard.
  BaselineOutput policyLoss(int batchIndex, int first, int last, torch::Tensor& reward);
  BaselineOutput imitationLoss(int batchIndex, int first, int last, torch::Tensor& reward);
  /// The labels' log-likelihood under the actor, each label's likeliest equivalent tour
  /// (label_orders), seen through a random symmetry when `augment` (label_symmetries):
  /// {Σ log p over the IoTD steps (a scalar with the graph), the number of those steps}.
  TourLikelihood labelLikelihood(const std::vector<const Label*>& labels, bool augment);
  /// imitation: the labels (built once), and this epoch's order of them.
  void drawLabelOrder(std::ostream& progress);
  using Clock = std::chrono::steady_clock;
  /// The progress bar on a terminal, else a plain line every 30 s.
  void showProgress(std::ostream& progress, bool terminal, int epoch, int batch, int batches, Clock::time_point start,
                    Clock::time_point& lastLine, double reward, double loss) const;
  void validate(EpochSummary& summary);
  /// Rank 0 after each epoch: validates, keeps best.pt / model.pt, logs and checkpoints.
  void validateAndSave(EpochSummary& summary, std::ostream& progress);
  /// stop_when_flat: whether the best validation is that share of the epochs done behind.
  bool validationIsFlat() const;
  int epochsSinceBestValidation() const;
  /// Sums the ranks' gradients (each rank's weighted by `share`, its part of the global rows)
  /// and the step's figures; returns them summed: {reward Σ, rows, baseline Σ, actor loss,
  /// critic loss, non-finite ranks}.
  std::vector<double> synchroniseStep(double share, std::vector<double> figures);
  /// Throws if the ranks' weights differ (they never should: a safety net, once an epoch).
  void checkRanksAgree();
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
  std::vector<Label> labels_;             ///< imitation: the labelled pool, held-out labels last
  std::size_t trainableLabels_ = 0;       ///< imitation: labels_[0, trainableLabels_) are trained on
  std::vector<std::size_t> labelOrder_;   ///< imitation: this epoch's order of labels_
  int epoch_ = 0;
  double bestValidation_ = INFINITY;     ///< the selection's criterion of best.pt's epoch
  std::vector<double> validationHistory_;  ///< every epoch's validation energy, for average5
};

/// The config stored in outDir/checkpoint.pt; InputError if there is none or it is unreadable.
TrainingConfig storedTrainingConfig(const std::string& outDir);
/// A checkpoint file's bytes (InputError if there is none), and the config stored in them.
std::string readCheckpointBytes(const std::string& path);

/// The validation curve of a run's log.csv (validation_energy_j per epoch) as a PNG titled
/// `title`. The first one to three epochs, when they reach far above the rest (a model still
/// untrained, or its first steps' spike), are clipped at the frame and said under the title, so
/// that they do not flatten the rest of the curve. Returns that note ("" when nothing is clipped).
/// What a curve says beside the energies: what it was validated on, the epoch best.pt holds
/// (marked), and a yardstick line.
struct CurveMarks {
  std::string validation;     ///< "validation: 20 instances of N = 100"; empty: not said
  std::string selection;      ///< the run's selection rule (best, average5, last); empty: no mark
  double yardstickJ = 0.0;    ///< > 0: a dashed line there …
  std::string yardstickLabel; ///< … labelled so
};
std::string renderValidationCurve(const std::string& logCsv, const std::string& title, const std::string& path,
                                  const CurveMarks& marks = {});
/// The epoch (1-based) whose model best.pt holds under `selection`, from the validation energies
/// of epochs 1 … E: the least (the first of equals), the last of the five-epoch window of least
/// mean (from epoch 5 on), or the last; 0 when there is none.
int selectedEpoch(const std::vector<double>& validation, const std::string& selection);
/// "validation: 20 instances of N = 100" or "validation: 200 × N = 100, 40 × N = 300".
std::string validationDescription(const TrainingConfig& config);
TrainingConfig trainingConfigOfCheckpoint(const std::string& bytes, const std::string& source);

/// The paper's Min./Ave./Std. of total energy, mean UAV count and mean time per instance.
struct EvaluationSummary {
  double minEnergyJ = 0.0, meanEnergyJ = 0.0, stdEnergyJ = 0.0, meanUavs = 0.0, meanMs = 0.0;
  int instances = 0;
};
/// With a time limit, each decode is followed by local search until the limit (the decode's own
/// time counted), as `plan --time-limit`.
EvaluationSummary evaluateModel(Policy& model, const std::vector<Scenario>& scenarios, const DecodeOptions& decode,
                                torch::Device device, std::optional<double> timeLimitSeconds = std::nullopt);
/// The same over `instances` generated instances of `preset` with seeds seed, seed + 1, ….
EvaluationSummary evaluateModel(Policy& model, const std::string& preset, int n, int instances, std::uint64_t seed,
                                const DecodeOptions& decode, torch::Device device,
                                std::optional<double> timeLimitSeconds = std::nullopt);

}  // namespace autowpt::neural
