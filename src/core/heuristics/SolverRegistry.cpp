#include "heuristics/SolverRegistry.h"

#include <fmt/format.h>

#include <chrono>
#include <map>

#include "heuristics/NearestNeighbour.h"
#include "heuristics/Savings.h"
#include "system/InputError.h"

namespace autowpt::heuristics {

namespace {
const std::map<std::string, ClassicalSolver>& registry() {
  static const std::map<std::string, ClassicalSolver> solvers = {
      {"nearest", [](const ProblemData& p, const SolveOptions&) { return solveNearestNeighbour(p); }},
      {"savings", [](const ProblemData& p, const SolveOptions& o) { return solveSavings(p, o.threads); }},
  };
  return solvers;
}
}  // namespace

std::vector<std::string> classicalSolverNames() {
  std::vector<std::string> names;
  for (const auto& [name, solver] : registry()) names.push_back(name);
  return names;
}

bool isClassicalSolver(const std::string& name) { return registry().count(name) > 0; }

Plan solveClassical(const std::string& name, const ProblemData& problem, const SolveOptions& options) {
  auto it = registry().find(name);
  if (it == registry().end())
    throw InputError("--solver", "", name,
                     fmt::format("is not a known solver (known: {})", fmt::join(classicalSolverNames(), ", ")));
  const auto start = std::chrono::steady_clock::now();
  Plan plan = it->second(problem, options);
  plan.computeMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  plan.solver = name;
  return plan;
}

}  // namespace autowpt::heuristics
