#include "planning/Pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "heuristics/NearestNeighbour.h"
#include "heuristics/Savings.h"
#include "search/Improver.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::planning {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point begin) { return std::chrono::duration<double>(Clock::now() - begin).count(); }

/// What verification and the figures cost after the search, kept out of the search's share so
/// that the limit holds: about a microsecond an IoTD, and a little to spare.
double reserveSeconds(std::size_t n) { return 0.002 + 2e-6 * static_cast<double>(n); }

double energyOf(const ProblemData& problem, const Plan& plan) { return evaluatePlan(problem, plan).totalEnergyJ; }

/// Local search on `start` within what is left of the limit (and/or an iteration count).
Plan improveWithin(const ProblemData& problem, Plan start, std::uint64_t seed, std::optional<double> seconds,
                   std::optional<std::size_t> iterations, const std::atomic<bool>* stop, bool* interrupted) {
  search::ImproveOptions improve;
  improve.timeLimitSeconds = seconds.value_or(0.0);
  if (iterations) improve.maxIterations = *iterations;
  improve.seed = seed;
  improve.stop = stop;
  search::ImproveStats stats;
  Plan improved = search::improvePlan(problem, start, improve, &stats);
  improved.solver = start.solver + "+improve";
  improved.model = start.model;
  if (stats.stopped) *interrupted = true;
  return improved;
}

}  // namespace

double defaultTimeLimitSeconds(std::size_t n) { return std::clamp(static_cast<double>(n) / 400.0, 0.2, 5.0); }

std::size_t autoSavingsStride(std::size_t n, double limitSeconds, int threads, const AutoOptions& options) {
  if (options.savingsShare <= 0.0 || n < 2) return 0;
  const double perShape = options.savingsSecondsPerIotdShape * static_cast<double>(n) / std::max(1, threads);
  const double affordable = options.savingsShare * limitSeconds / perShape;
  // Every shape savings would run on its own (its thinning above 1000 IoTDs included) fits: its
  // own choice; fewer than the fewest worth a start: none; else every k-th of the 240.
  if (affordable >= static_cast<double>(heuristics::savingsShapeCount(n))) return 1;
  if (affordable < static_cast<double>(options.fewestSavingsShapes)) return 0;
  return static_cast<std::size_t>(std::ceil(240.0 / std::floor(affordable)));
}

void checkPlanRequest(const PlanRequest& request) {
  if (request.timeLimitSeconds && !(*request.timeLimitSeconds > 0.0 && *request.timeLimitSeconds <= 1e6))
    throw InputError("--time-limit", "", fmt::format("{}", *request.timeLimitSeconds), "must be more than 0 and at most 1e6 seconds");
  if (request.solver == "auto" && request.improveSeconds)
    throw InputError("--improve", "", fmt::format("{}", *request.improveSeconds),
                     "does not apply to --solver auto, which improves until its time limit (--time-limit)");
}

Planner::Planner(PlanRequest request) : request_(std::move(request)) {
  checkPlanRequest(request_);
  if (request_.solver != "auto") solver_ = prepareSolver(request_.solver, request_.options);
}

Plan Planner::plan(const ProblemData& problem, std::uint64_t seed) const {
  const PlanRequest& request = request_;
  const auto begin = Clock::now();
  const std::size_t n = problem.size();
  bool interrupted = false;
  Plan plan;
  std::optional<double> limit = request.timeLimitSeconds;
  if (request.solver == "auto") {
    // Without a limit, an iteration count alone bounds the search (the same plan anywhere).
    if (!limit && !request.improveIterations) limit = defaultTimeLimitSeconds(n);
    Plan start = heuristics::solveNearestNeighbour(problem);
    std::string startName = "nearest";
    const std::size_t stride = autoSavingsStride(n, limit.value_or(defaultTimeLimitSeconds(n)), request.options.threads, request.portfolio);
    if (stride > 0) {
      Plan savings = heuristics::solveSavings(problem, static_cast<std::size_t>(std::max(0, request.options.threads)), stride);
      if (energyOf(problem, savings) < energyOf(problem, start) - 1e-9) {
        start = std::move(savings);
        startName = "savings";
      }
    }
    start.solver = "auto:" + startName;
    start.model.clear();
    std::optional<double> left;
    if (limit) left = *limit - secondsSince(begin) - reserveSeconds(n);
    if (!left || *left > 0.0) {
      // A limit already spent by the starts leaves the better start as it is (the overrun is said).
      plan = improveWithin(problem, std::move(start), seed, left, request.improveIterations, request.stop, &interrupted);
    } else {
      plan = std::move(start);
    }
  } else {
    plan = solver_(problem, seed);
    std::optional<double> seconds = request.improveSeconds;
    if (limit) {
      // What the solver leaves of the limit goes to the search (`--improve S` caps it further);
      // a limit already spent leaves the plan as it is.
      const double left = *limit - secondsSince(begin) - reserveSeconds(n);
      seconds = seconds && *seconds > 0.0 ? std::min(*seconds, left) : left;
    }
    const bool improving = (seconds || request.improveIterations) && !(limit && *seconds <= 0.0);
    if (improving)  // `--improve` alone (0 seconds) is "to the first local optimum"
      plan = improveWithin(problem, std::move(plan), seed, seconds, request.improveIterations, request.stop, &interrupted);
  }
  const Verification verification = verifyPlan(problem.scenario(), plan);
  if (!verification.ok())
    throw std::logic_error(
        fmt::format("solver {} produced a plan the verifier rejects: {}", request.solver, verification.violations.front()));
  plan.computeMs = secondsSince(begin) * 1000.0;
  plan.timeLimitS = limit;
  plan.interrupted = interrupted;
  return plan;
}

Plan planProblem(const ProblemData& problem, const PlanRequest& request) { return Planner(request).plan(problem, request.options.seed); }

}  // namespace autowpt::planning
