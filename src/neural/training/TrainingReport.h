#pragma once
// What a training run reports: its log.csv rows (one per epoch), the progress of an epoch on the
// terminal or in a redirected log, and the validation curve (validation.png and the
// experiments' training curves).

#include <chrono>
#include <iosfwd>
#include <string>
#include <vector>

#include "neural/training/TrainingConfig.h"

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

/// log.csv's first line.
const char* trainingLogHeader();
/// One epoch's log.csv row.
std::string trainingLogRow(const EpochSummary& summary);
/// Field `column` (named in the log's header) of one log row; logs written before a column
/// existed lack it (NaN). Columns are found by name, so either layout resumes.
double logField(const std::string& header, const std::string& row, const std::string& column);

/// An epoch's progress: a bar redrawn on a terminal, else a plain line every 30 s, so that a long
/// epoch is never silent in a log file.
class EpochProgress {
 public:
  using Clock = std::chrono::steady_clock;
  /// From the first batch on (the ETA counts from now; the epoch's labels may have taken
  /// minutes before it); `terminal`: progress is the terminal's stdout.
  EpochProgress(std::ostream& progress, bool terminal, int epoch, int batches, Clock::time_point epochStart);
  /// After batch `batch` (0-based), with its reward and loss.
  void batchDone(int batch, double reward, double loss);
  /// The bar's line ended (on a terminal).
  void finish();

 private:
  std::ostream& progress_;
  bool terminal_;
  int epoch_, batches_;
  Clock::time_point start_, lastLine_;
};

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

}  // namespace autowpt::neural
