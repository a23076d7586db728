#pragma once
// An experiment's results (one row per cell, condition and test instance), read and written as
// CSV, and what is made of them: table.md (the paper's table shape, then every cell with its
// 95 % interval, its gap to the classical yardstick and a paired comparison with ATOM+TENMA),
// summary.json and the battery plot. Torch-free.

#include <cstdint>
#include <string>
#include <vector>

#include "neural/ModelConfig.h"

namespace autowpt::neural {

struct ExperimentCell {
  std::string label;
  Designer designer = Designer::Atom;
  Attention attention = Attention::Msa;
  Pooling pooling = Pooling::Mean;
  std::string trainer;     ///< empty for a classical planner
  bool classical = false;  ///< nearest, savings, savings+improve
};

struct ResultRow {
  ExperimentCell cell;
  double batteryMah = 0.0;  ///< the condition: the test set's battery (0: the preset's)
  int instance = 0;
  std::uint64_t seed = 0;   ///< the test instance's generator seed
  /// The cell's training seed (experiment --seeds: one model per seed); 0 for a classical planner
  /// and in results files written before seeds.
  std::uint64_t trainingSeed = 0;
  int n = 0;
  double energyJ = 0.0;
  int uavs = 0;
  double distanceM = 0.0;
  double seconds = 0.0;
};

/// The CSV (header experiment,cell,designer,attention,pooling,trainer,battery_mah,instance,
/// seed,training_seed,n,energy_j,uavs,distance_m,seconds; a classical row leaves designer to
/// trainer empty).
std::string writeResultRows(const std::vector<ResultRow>& rows, const std::string& experiment = "");
/// Reads what writeResultRows wrote (or, without training_seed, what it wrote before seeds);
/// InputError for anything else.
std::vector<ResultRow> readResultRows(const std::string& csv, const std::string& source);

struct ExperimentReport {
  std::string table;     ///< table.md
  std::string summary;   ///< summary.json
  std::string bestCell;  ///< the neural cell of least mean energy (over every condition)
};
/// `yardstick`: the classical cell the gaps are measured to (savings+improve), `described` as
/// the command it stands for. A cell trained with several seeds is, per instance, the mean over
/// its seeds: every interval and paired test is over instances of those means, and the table
/// adds the interval of the seeds' means (how far the training run alone moves the figure).
ExperimentReport buildReport(const std::string& experiment, const std::string& budget, const std::vector<ResultRow>& rows,
                             const std::string& yardstick, const std::string& described);

/// The battery sweep as the paper draws it, each cell's mean energy against the battery with the
/// yardstick among them (`path`), and as a second panel the mean per-instance gap to `yardstick`
/// (a classical cell, `described` as its command), PATH-gap.png; one series per cell, error bars
/// the 95 % interval of the mean over the test instances; a cell far above every other is left
/// out of both and named, with its range, under the title.
void renderBatteryChart(const std::vector<ResultRow>& rows, const std::string& yardstick, const std::string& described,
                        const std::string& path);

}  // namespace autowpt::neural
