#pragma once
// The paper's experiments (§IV), one command each: a grid of cells, each cell a model
// trained under one budget (or reused from --config) and evaluated on a fixed test set, beside
// the classical planners on the same instances. Outputs in DIR: results.csv, table.md,
// summary.json and the plots (battery.png, field-map.png; per cell training.png).
//
//   attention  ATOM × attention (msa, luong, area) × pooling (mean, sum, max), tenma   Table III
//   trainers   designer (pn, gnn, gpn, atom) × trainer (reinforce, ac, a2c, tenma)      Table IV
//   battery    every designer (tenma, trained on batteries 1700–2550 mAh) tested at six
//              batteries from 1700 to 2550 mAh                                        Fig. battery
//   field      every designer × attention kind on the 125-IoTD field preset         Table VI
//
// Budgets: smoke (seconds, for tests), cpu (every cell the same number of training instances;
// the whole experiment within about 10 hours of this 2-core machine), paper (the paper's N = 500,
// 500 epochs × 10 000 instances, batch 100: for a GPU).

#include <iosfwd>
#include <string>
#include <vector>

namespace autowpt::neural {

struct ExperimentOptions {
  std::string experiment;   ///< attention | trainers | battery | field, or render (outDir's tables again)
  std::string outDir;
  std::string budget = "cpu";
  std::string configPath;   ///< optional: {"models": {"CELL": "model.pt"}, "test_instances": K, "improve_seconds": S}
  bool resume = false;
  /// Training seeds per cell (15, 16, …): 0 takes the budget's (3 at cpu, 1 at smoke and paper).
  int seeds = 0;
  /// The cells to run, in this order (--cells): empty runs every cell of the experiment. A
  /// subset is what a long budget affords; the tables then test only the claims whose cells
  /// all ran, and say so of the others.
  std::vector<std::string> cells;
  std::string device = "cpu";
  int threads = 0;
  /// Seeds trained at once (--jobs): this process and jobs − 1 worker processes of this program,
  /// each claiming one seed at a time by a lock in the seed's folder. Processes, not threads:
  /// a seed's model then depends on its seed alone, as in a run of one job.
  int jobs = 1;
  /// A worker (--worker-of PID, set by the process that started it): trains unclaimed seeds of
  /// the folder that PID holds, and leaves the yardsticks and the tables to it.
  int workerOf = 0;
};

/// The paper's experiments by name (here, so that the CLI checks a name before it loads the plugin).
inline std::vector<std::string> experimentNames() { return {"attention", "trainers", "battery", "field"}; }
/// The labels of an experiment's cells, neural and classical, in the order it runs them.
std::vector<std::string> experimentCellLabels(const std::string& experiment);

/// Runs (or with `resume` continues) the experiment, printing progress. Throws InputError for
/// bad options, a folder that holds another experiment, or a resume whose options differ.
void runExperiment(const ExperimentOptions& options, std::ostream& progress);

}  // namespace autowpt::neural
