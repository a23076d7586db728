#include "planning/Pipeline.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "heuristics/NearestNeighbour.h"
#include "heuristics/Savings.h"
#include "search/Improver.h"
#include "search/Split.h"
#include "system/InputError.h"
#include "system/Verifier.h"

namespace autowpt::planning {

namespace {

/// Whether every route fits its UAV's storage and battery at the flown distances.
bool fitsEveryUav(const ProblemData& problem, const Plan& plan) {
  for (const Route& route : plan.routes) {
    double dataBits = 0.0, hoverJ = 0.0;
    for (std::size_t i : route.iotds) dataBits += problem.dataBits(i), hoverJ += problem.hoverEnergy(i);
    if (dataBits > problem.storageBits() || problem.flightJoulesPerMetre() * routeDistance(problem, route.iotds) + hoverJ > problem.batteryJ())
      return false;
  }
  return true;
}

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point begin) { return std::chrono::duration<double>(Clock::now() - begin).count(); }

/// What verification and the figures cost after the search, kept out of the search's share so
/// that the limit holds: about a microsecond an IoTD, and a little to spare. Round no-fly zones
/// the verifier tests every leg against them: at N = 10 004 with 100 zones it took 31 ms and
/// the search's last descent ended 14 ms after its deadline (plans 25 ms over the limit).
double reserveSeconds(std::size_t n, bool zones) { return 0.002 + (zones ? 5e-6 : 2e-6) * static_cast<double>(n); }

double energyOf(const ProblemData& problem, const Plan& plan) { return evaluatePlan(problem, plan).totalEnergyJ; }

/// auto's start: nearest, and savings with the shapes `limitSeconds` buys, whichever is better.
Plan portfolioStart(const ProblemData& problem, double limitSeconds, const PlanRequest& request) {
  Plan start = heuristics::solveNearestNeighbour(problem);
  std::string name = "nearest";
  const std::size_t stride = autoSavingsStride(problem.size(), limitSeconds, request.options.threads, request.portfolio);
  if (stride > 0) {
    Plan savings = heuristics::solveSavings(problem, static_cast<std::size_t>(std::max(0, request.options.threads)), stride);
    if (energyOf(problem, savings) < energyOf(problem, start) - 1e-9) {
      start = std::move(savings);
      name = "savings";
    }
  }
  start.solver = "auto:" + name;
  start.model.clear();
  return start;
}

}  // namespace

double defaultTimeLimitSeconds(std::size_t n) { return std::clamp(static_cast<double>(n) / 400.0, 0.2, 5.0); }

std::size_t autoSavingsStride(std::size_t n, double limitSeconds, int threads, const AutoOptions& options) {
  if (options.savingsShare <= 0.0 || n < 2) return 0;
  // The shapes run side by side on the threads; the fixed part is counted whole.
  const double perShape = options.savingsSecondsPerIotdShape * static_cast<double>(n) / std::max(1, threads);
  const double fixed = options.savingsSecondsPerIotd * static_cast<double>(n);
  const double affordable = (options.savingsShare * limitSeconds - fixed) / perShape;
  // Every shape savings would run on its own (its thinning above 1000 IoTDs included) fits: its
  // own choice; fewer than the fewest worth a start: none; else every k-th of the grid.
  if (affordable >= static_cast<double>(heuristics::savingsShapeCount(n))) return 1;
  if (affordable < static_cast<double>(options.fewestSavingsShapes)) return 0;
  return static_cast<std::size_t>(std::ceil(static_cast<double>(heuristics::kSavingsShapes) / std::floor(affordable)));
}

void checkTimeLimit(std::optional<double> seconds) {
  if (seconds && !(*seconds > 0.0 && *seconds <= 1e6))
    throw InputError("--time-limit", "", fmt::format("{}", *seconds), "must be more than 0 and at most 1e6 seconds");
}

void checkPlanRequest(const PlanRequest& request) {
  checkTimeLimit(request.timeLimitSeconds);
  if (request.solver == "auto" && request.improveSeconds)
    throw InputError("--improve", "", fmt::format("{}", *request.improveSeconds),
                     "does not apply to --solver auto, which improves until its time limit (--time-limit)");
}

Planner::Planner(PlanRequest request) : request_(std::move(request)) {
  checkPlanRequest(request_);
  if (request_.solver != "auto") solver_ = prepareSolver(request_.solver, request_.options);
}

Plan Planner::plan(const ProblemData& problem, std::uint64_t seed, const std::atomic<bool>* stop,
                   std::optional<Clock::time_point> startedAt) const {
  const PlanRequest& request = request_;
  const auto begin = startedAt.value_or(Clock::now());
  const std::size_t n = problem.size();
  const bool portfolio = request.solver == "auto";
  std::optional<double> limit = request.timeLimitSeconds;
  // auto without a limit has its default one, unless an iteration count alone bounds its search
  // (then it has no clock: the same plan anywhere).
  if (portfolio && !limit && !request.improveIterations) limit = defaultTimeLimitSeconds(n);
  const std::atomic<bool>* stopFlag = stop ? stop : request.stop;
  Plan plan = portfolio ? portfolioStart(problem, limit.value_or(defaultTimeLimitSeconds(n)), request) : solver_(problem, seed, stopFlag);
  // The neural planners decode from positions and do not see no-fly zones: a route the detours
  // make too long for its battery is cut again by the optimal split, at the flown distances.
  if (problem.clearPaths() && !fitsEveryUav(problem, plan)) {
    Plan split = search::splitPlan(problem, plan);
    split.solver = plan.solver + "+split";
    plan = std::move(split);
  }
  // A stop during a decode's +resolve or +reencode ended it early: the plan says so.
  const bool stoppedInConstruction = stopFlag && stopFlag->load();

  // The search: auto's always; another solver's when asked for or when a limit leaves it time.
  // What the construction left of the limit goes to it (`--improve S` caps it further); a limit
  // already spent leaves the plan as it is (the caller says the overrun).
  std::optional<double> seconds = request.improveSeconds;
  bool searching = portfolio || seconds || request.improveIterations || limit;
  if (limit) {
    const double left = *limit - secondsSince(begin) - reserveSeconds(n, problem.clearPaths() != nullptr);
    seconds = seconds && *seconds > 0.0 ? std::min(*seconds, left) : left;
    searching = searching && left > 0.0;
  }
  bool interrupted = stoppedInConstruction;
  if (searching && !stoppedInConstruction) {
    search::ImproveOptions improve;
    improve.timeLimitSeconds = seconds.value_or(0.0);  // 0 without a limit: to the first local optimum
    if (request.improveIterations) improve.maxIterations = *request.improveIterations;
    improve.seed = seed;
    improve.stop = stopFlag;
    // Within a time limit the search uses the threads too (searches side by side from the best
    // of the last epoch, search/Improver.h); an iteration count keeps one search, the same plan
    // on any machine.
    improve.threads = request.options.threads;  // 0: every core, as savings takes it
    search::ImproveStats stats;
    Plan improved = search::improvePlan(problem, plan, improve, &stats);
    improved.solver = plan.solver + "+improve";
    improved.model = plan.model;
    interrupted = interrupted || stats.stopped;
    plan = std::move(improved);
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
