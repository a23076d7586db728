#pragma once
// The subcommands of the `autowpt` executable. Each returns the process exit code: 0 success,
// 1 infeasible plan (verify), 2 bad input (thrown as InputError and mapped in main).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "neural/NeuralPlanner.h"
#include "neural/experiments/Experiment.h"

namespace autowpt::cli {

struct GenerateArgs {
  std::string preset = "paper";
  std::optional<std::size_t> n;
  std::uint64_t seed = 1;
  std::vector<std::string> overrides;
  std::string output;  ///< empty: stdout
};
int runGenerate(const GenerateArgs& args);

struct EnergyArgs {
  std::string scenario;
};
int runEnergy(const EnergyArgs& args);

struct PlanArgs {
  std::string scenario;
  std::string solver = "auto";  ///< the classical portfolio within a time limit
  std::uint64_t seed = 1;
  std::string output;   ///< plan JSON; empty: stdout
  std::string map;      ///< .svg or .png, optional
  std::string geojson;  ///< GeoJSON routes, optional (geodetic scenarios)
  std::string timeline; ///< per-stop timeline CSV, optional
  std::string qgcFolder; ///< QGroundControl missions, one uav-K.plan per UAV, optional
  std::string origin;    ///< "LAT,LON" of the depot for --qgc with a planar scenario
  /// --improve: local search after the solver; seconds of further perturbation (0: stop at
  /// the first local optimum). Absent: no improvement.
  std::optional<double> improveSeconds;
  std::optional<std::size_t> improveIterations;  ///< deterministic perturbation budget
  /// --time-limit: the whole planning's wall clock; what the solver leaves goes to the search.
  std::optional<double> timeLimitSeconds;
  // Neural solvers (--solver atom, pn, gnn, gpn).
  std::string model;  ///< empty: for atom $AUTOWPT_MODEL, else the shipped models/atom-paper/model.pt
  bool neuralOptionsGiven = false;  ///< --model, --decode or --device on the command line
  std::string decode = "greedy";
  std::string device = "cpu";
  int threads = 0;
};
int runPlan(const PlanArgs& args);

struct VerifyArgs {
  std::string scenario;
  std::string plan;
};
int runVerify(const VerifyArgs& args);

struct ModelInitArgs {
  std::string config;  ///< model config JSON; empty: docs/model.md defaults
  std::uint64_t seed = 1;
  std::string output;
};
int runModelInit(const ModelInitArgs& args);

struct ModelAverageArgs {
  std::vector<std::string> inputs;
  std::string output;
};
int runModelAverage(const ModelAverageArgs& args);

struct ModelSetArgs {
  std::string input;
  std::vector<std::string> assignments;
  std::string output;
};
int runModelSet(const ModelSetArgs& args);

/// Training and evaluation take the neural part's own option structs (its header is torch-free).
int runTrain(const neural::TrainOptions& args);
int runEval(const neural::EvalOptions& args);
int runExperiment(const neural::ExperimentOptions& args);

}  // namespace autowpt::cli
