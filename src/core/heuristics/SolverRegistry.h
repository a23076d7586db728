#pragma once
// Classical planners by name, so the CLI and the benchmarks pick them the same way.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "system/Plan.h"

namespace autowpt::heuristics {

struct SolveOptions {
  std::uint64_t seed = 1;
  std::size_t threads = 0;  ///< savings' shapes side by side on this many threads (0: every core)
};

using ClassicalSolver = std::function<Plan(const ProblemData&, const SolveOptions&)>;

std::vector<std::string> classicalSolverNames();
bool isClassicalSolver(const std::string& name);
/// Runs the named solver and records its wall time in Plan::computeMs. Throws InputError
/// listing the known names for an unknown one.
Plan solveClassical(const std::string& name, const ProblemData& problem, const SolveOptions& options);

}  // namespace autowpt::heuristics
