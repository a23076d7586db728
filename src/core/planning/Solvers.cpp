#include "planning/Solvers.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "heuristics/SolverRegistry.h"
#include "planning/Designers.h"
#include "system/InputError.h"

namespace autowpt::planning {

namespace {
NeuralBackend& backend() {
  static NeuralBackend instance;
  return instance;
}
}  // namespace

std::vector<std::string> neuralSolverNames() {
  std::vector<std::string> names;
  for (const auto& [designer, name] : designerTable()) names.push_back(name);
  return names;
}

std::vector<std::string> solverNames() {
  std::vector<std::string> names = {"auto"};
  if (hasNeuralBackend())
    for (const std::string& name : neuralSolverNames()) names.push_back(name);
  for (const std::string& name : heuristics::classicalSolverNames()) names.push_back(name);
  return names;
}

bool isNeuralSolver(const std::string& name) {
  const auto names = neuralSolverNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

bool isKnownSolver(const std::string& name) {
  return name == "auto" || heuristics::isClassicalSolver(name) || (hasNeuralBackend() && isNeuralSolver(name));
}

void setNeuralBackend(NeuralBackend b) { backend() = std::move(b); }
bool hasNeuralBackend() { return static_cast<bool>(backend()); }

void checkSolveOptions(const std::string& solver, const SolveOptions& options, bool neuralOptionsGiven) {
  if (!isKnownSolver(solver))
    throw InputError("--solver", "", solver, fmt::format("is not a known solver (known: {})", fmt::join(solverNames(), ", ")));
  if (isNeuralSolver(solver)) {
    parseDecode(options.decode);  // throws naming --decode
    if (options.device != "cpu" && options.device != "cuda") throw InputError("--device", "", options.device, "must be cpu or cuda");
  } else if (neuralOptionsGiven) {
    throw InputError("--solver", "", solver,
                     fmt::format("is {}: --decode, --model and --device apply to the neural solvers only",
                                 solver == "auto" ? "the classical portfolio" : "classical"));
  }
}

PreparedSolver prepareSolver(const std::string& solver, const SolveOptions& options) {
  if (isNeuralSolver(solver)) {
    if (!hasNeuralBackend()) throw InputError("--solver", "", solver, "needs the neural part, which this build does not have");
    return backend()(solver, options);
  }
  if (solver == "auto")  // a portfolio around a time limit, not one constructor: planning::Planner runs it
    throw std::logic_error("auto has no prepared solver: plan it through planning::Planner");
  if (!heuristics::isClassicalSolver(solver))
    throw InputError("--solver", "", solver, fmt::format("is not a known solver (known: {})", fmt::join(solverNames(), ", ")));
  return [solver](const ProblemData& problem, std::uint64_t seed, const std::atomic<bool>*) {
    heuristics::SolveOptions classical;
    classical.seed = seed;
    return heuristics::solveClassical(solver, problem, classical);
  };
}

Plan solve(const std::string& solver, const ProblemData& problem, const SolveOptions& options) {
  return prepareSolver(solver, options)(problem, options.seed, nullptr);
}

}  // namespace autowpt::planning
