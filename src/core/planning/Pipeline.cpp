#include "planning/Pipeline.h"

#include <fmt/format.h>

#include <stdexcept>

#include "search/Improver.h"
#include "system/Verifier.h"

namespace autowpt::planning {

Planner::Planner(PlanRequest request) : request_(std::move(request)), solver_(prepareSolver(request_.solver, request_.options)) {}

Plan Planner::plan(const ProblemData& problem, std::uint64_t seed) const {
  const PlanRequest& request = request_;
  Plan plan = solver_(problem, seed);
  if (request.improveSeconds || request.improveIterations) {
    search::ImproveOptions improve;
    improve.timeLimitSeconds = request.improveSeconds.value_or(0.0);
    if (request.improveIterations) improve.maxIterations = *request.improveIterations;
    improve.seed = seed;
    search::ImproveStats stats;
    Plan improved = search::improvePlan(problem, plan, improve, &stats);
    improved.solver = plan.solver + "+improve";
    improved.model = plan.model;
    improved.computeMs = plan.computeMs + stats.seconds * 1000.0;
    plan = std::move(improved);
  }
  const Verification verification = verifyPlan(problem.scenario(), plan);
  if (!verification.ok())
    throw std::logic_error(
        fmt::format("solver {} produced a plan the verifier rejects: {}", request.solver, verification.violations.front()));
  return plan;
}

Plan planProblem(const ProblemData& problem, const PlanRequest& request) { return Planner(request).plan(problem, request.options.seed); }

}  // namespace autowpt::planning
