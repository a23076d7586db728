#pragma once
// One solver registry for classical and neural planners (`plan --solver NAME`): nearest and
// savings are built in; atom, pn, gnn and gpn (the neural designers, docs/model.md) run through a
// neural backend that whoever can load the neural part installs (the CLI's plugin loader), so
// this library stays torch-free.

#include <cstdint>
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "planning/DecodeOptions.h"
#include "system/Plan.h"

namespace autowpt::planning {

struct SolveOptions {
  std::uint64_t seed = 1;
  // Neural solvers only.
  std::string model;              ///< model file; its designer must be the solver's name
  std::string decode = "greedy";  ///< the --decode text (parseDecode)
  std::string device = "cpu";
  int threads = 0;                ///< 0: LibTorch's default
};

/// A solver with everything it needs loaded (a neural one: its model file), ready to plan many
/// scenarios warm; the seed is each call's. Safe to call from several threads at once. `stop`
/// (may be null), once true, ends a long decode's optional parts (+resolve, +reencode) with the
/// best plan so far; a construction itself runs to its end.
using PreparedSolver = std::function<Plan(const ProblemData&, std::uint64_t seed, const std::atomic<bool>* stop)>;

/// A neural backend: loads options.model for `solver` (a neural designer's name) and returns the
/// planner that decodes with it.
using NeuralBackend = std::function<PreparedSolver(const std::string& solver, const SolveOptions&)>;

std::vector<std::string> neuralSolverNames();  ///< the designers' names (planning/Designers.h): atom, pn, gnn, gpn
std::vector<std::string> solverNames();        ///< auto, the neural ones (when a backend is installed), then the classical ones
bool isNeuralSolver(const std::string& name);
bool isKnownSolver(const std::string& name);

void setNeuralBackend(NeuralBackend backend);
bool hasNeuralBackend();

/// Checks a solver name and its options before any planning (and before the neural part
/// loads): InputError for an unknown solver (listing the known ones), a bad --decode, or
/// neural-only options given to a classical solver.
void checkSolveOptions(const std::string& solver, const SolveOptions& options, bool neuralOptionsGiven);

/// The named solver, loaded once (options.seed is not used: each call passes its own). `auto` is
/// none: planning::Planner runs the portfolio itself.
PreparedSolver prepareSolver(const std::string& solver, const SolveOptions& options);

/// Runs the named solver once; Plan::computeMs is its wall time (for a neural one without the
/// model's loading).
Plan solve(const std::string& solver, const ProblemData& problem, const SolveOptions& options);

}  // namespace autowpt::planning
