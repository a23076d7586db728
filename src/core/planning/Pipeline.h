#pragma once
// The planning pipeline every front end uses: solve → improve (optional local search) →
// verify. Nothing leaves it without passing the independent verifier.

#include <optional>
#include <string>

#include "planning/Solvers.h"
#include "system/Plan.h"

namespace autowpt::planning {

struct PlanRequest {
  std::string solver = "savings";
  SolveOptions options;
  /// Local search after the solver: seconds of further perturbation (0: stop at the first
  /// local optimum) and/or an iteration budget. Neither: no improvement.
  std::optional<double> improveSeconds;
  std::optional<std::size_t> improveIterations;
};

/// The pipeline with its solver loaded once (a neural model is read when it is made), for
/// planning many scenarios warm. const and thread-safe: threads may plan with one Planner.
class Planner {
 public:
  /// Throws InputError for an unknown solver or a model that does not load.
  explicit Planner(PlanRequest request);
  /// The verified plan of `problem` (request.options.seed is replaced by `seed`).
  Plan plan(const ProblemData& problem, std::uint64_t seed) const;
  const PlanRequest& request() const { return request_; }

 private:
  PlanRequest request_;
  PreparedSolver solver_;
};

/// The verified plan of `request` for `problem` (its scenario); Plan::computeMs counts solver
/// and improvement. Throws InputError for bad options, std::logic_error if the verifier
/// rejects a plan (a solver bug).
Plan planProblem(const ProblemData& problem, const PlanRequest& request);

}  // namespace autowpt::planning
