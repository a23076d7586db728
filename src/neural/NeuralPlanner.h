#pragma once
// The neural planners as the CLI sees them: a torch-free interface, so the command line does
// not compile LibTorch headers.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "planning/Solvers.h"
#include "system/Plan.h"

namespace autowpt::neural {

/// Loads the model file options.model, whose designer must be `solver` (atom, pn, gnn or gpn; a
/// one-line InputError naming both otherwise), and returns the planner that decodes with it
/// (options.decode, device, threads; the seed is each call's). Throws InputError for a bad model
/// file or option. The neural backend of planning::prepareSolver.
planning::PreparedSolver prepareModelPlanner(const std::string& solver, const planning::SolveOptions& options);

/// Writes a randomly initialised model (config from `configPath`, or the docs/model.md defaults: ATOM;
/// the config's `designer` and `attention` pick any other).
/// Returns the designer's name.
std::string writeInitialModel(const std::string& configPath, std::uint64_t seed, const std::string& output);

/// `autowpt model average`: the element-wise mean of the weights of models with one config (a
/// "model soup": runs fine-tuned from one ancestor usually average to a model better than each).
/// Throws InputError naming a file that does not load or whose config differs from the first's.
void averageModelFiles(const std::vector<std::string>& inputs, const std::string& output);

struct TrainOptions {
  std::string configPath;
  std::string outDir;
  bool resume = false;
  bool force = false;  ///< start afresh in a folder that holds a run (its run files are removed)
  int epochs = 0;      ///< > 0: train to this many epochs (overrides the config; extends a resumed run)
  std::string device = "cpu";
  int threads = 0;
  // Data-parallel training; unset values come from torchrun's environment variables.
  int worldSize = 0;            ///< 0: not given (WORLD_SIZE, else 1)
  int rank = -1;                ///< −1: not given (RANK, else 0)
  std::string master;           ///< "ADDR:PORT" of rank 0; empty: MASTER_ADDR and MASTER_PORT
  std::string backend = "auto";
  double distTimeoutSeconds = 600.0;
  /// imitation: build (or finish) the config's label file and stop; `labelJobs` instances are
  /// labelled side by side, one thread each (also when the training run itself builds them).
  bool labelsOnly = false;
  int labelJobs = 1;
};
/// `autowpt train`: trains, printing progress to stdout. Throws InputError for bad input: a
/// fresh run into a folder that holds one (without `force`), a resume whose --config differs
/// from the run's stored config (other than in `epochs`), or `epochs` below those done.
void trainModel(const TrainOptions& options);

struct EvalOptions {
  std::string modelPath;
  std::string preset = "paper";
  int n = 500;
  int instances = 100;
  std::uint64_t seed = 1;
  std::string decode = "greedy";
  std::string device = "cpu";
  int threads = 0;
  bool compare = false;  ///< also plan the same instances with nearest and savings, with ATOM's gap to each
  /// Each plan's wall-clock limit: the decode, then local search with what it left (and with
  /// --compare, auto within the same limit beside nearest and savings).
  std::optional<double> timeLimitSeconds;
};
/// `autowpt eval`: prints Min./Ave./Std. of total energy, mean UAVs and time per instance.
void evaluateModelFile(const EvalOptions& options);

/// What the neural plugin (libautowpt_neural_plugin.so) offers the CLI. The CLI loads it only
/// when a command needs it, so that the torch-free commands start in milliseconds instead of
/// waiting for LibTorch to load.
/// `autowpt model set`: the model of `input` with its decode-time options changed (`local_term`,
/// `local_k`, `local_weight`, `esf_n_train`, `esf_decoder`: key=value), every weight kept; a
/// local term new to the model starts with w = local_weight. Throws InputError for other keys.
void reconfigureModelFile(const std::string& input, const std::vector<std::string>& assignments, const std::string& output);

struct ExperimentOptions;

struct NeuralApi {
  planning::PreparedSolver (*prepareModelPlanner)(const std::string&, const planning::SolveOptions&);
  std::string (*writeInitialModel)(const std::string&, std::uint64_t, const std::string&);
  void (*trainModel)(const TrainOptions&);
  void (*evaluateModelFile)(const EvalOptions&);
  void (*averageModelFiles)(const std::vector<std::string>&, const std::string&);
  void (*reconfigureModelFile)(const std::string&, const std::vector<std::string>&, const std::string&);
  /// `autowpt experiment` (experiments/Experiment.h), progress on stdout.
  void (*runExperiment)(const ExperimentOptions&);
};

}  // namespace autowpt::neural

/// The plugin's one entry point.
extern "C" const autowpt::neural::NeuralApi* autowpt_neural_api();
