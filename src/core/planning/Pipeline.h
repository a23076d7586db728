#pragma once
// The planning pipeline every front end uses: solve → improve (optional local search) →
// verify. Nothing leaves it without passing the independent verifier.
//
// `auto` (the default of `plan`) is a portfolio within a time limit: a nearest-neighbour start,
// a savings start with as many shapes as the limit allows, the better of the two improved by
// local search until the limit (docs/planners.md, "auto"). Its choices follow from N, the limit
// and --threads alone, never from a clock, so the same seed and iteration count give the same
// plan on any machine.

#include <atomic>
#include <chrono>
#include <optional>
#include <string>

#include "planning/Solvers.h"
#include "system/Plan.h"

namespace autowpt::planning {

/// The portfolio's rule (chosen on the tuning scenarios of bench_pipelines, docs/benchmarks.md).
struct AutoOptions {
  /// The share of the limit a savings start may take; 0: a nearest-neighbour start only. 0.15
  /// was best or within about a standard error of the best at every N and limit of the tuning
  /// table (bench/pipelines-tuning.md: 0, 0.15, 0.3, 0.5 and the whole start at N 100–2000, 1 s
  /// and the default limit, with the cost model below).
  double savingsShare = 0.15;
  /// Savings' cost model on one thread: a fixed part an IoTD (the candidate pairs, the polish)
  /// and a part an IoTD and shape (one pass of the merges). Measured by `bench_pipelines
  /// --calibrate-savings` on the development machine (2-core EPYC: 2–3·10⁻⁵ and 3–4.5·10⁻⁶ s at
  /// N 500–2000) and rounded up a little, so that the start fits its share on slower ones too.
  double savingsSecondsPerIotd = 4e-5;
  double savingsSecondsPerIotdShape = 5e-6;
  /// Fewer shapes than this are not worth a savings start.
  std::size_t fewestSavingsShapes = 8;
};

/// auto's time limit when none is given: N / 400 seconds, from 0.2 s to 5 s (0.25 s at N = 100,
/// 1.25 s at 500, 2.5 s at 1000, 5 s from 2000 on).
double defaultTimeLimitSeconds(std::size_t n);

/// The savings shape stride auto uses for N IoTDs within `limitSeconds` on `threads` threads
/// (0 counts as one); 0 when no savings start fits.
std::size_t autoSavingsStride(std::size_t n, double limitSeconds, int threads, const AutoOptions& options);

struct PlanRequest {
  std::string solver = "auto";
  SolveOptions options;
  /// Local search after the solver: seconds of further perturbation (0: stop at the first
  /// local optimum) and/or an iteration budget. Neither: no improvement (auto: until the limit).
  std::optional<double> improveSeconds;
  std::optional<std::size_t> improveIterations;
  /// The whole planning's wall clock (construction, improvement, verification): what the
  /// constructor leaves is spent improving. auto without one: defaultTimeLimitSeconds(N),
  /// unless improveIterations bounds the search instead.
  std::optional<double> timeLimitSeconds;
  AutoOptions portfolio;
  /// A stop request (Ctrl-C): the search ends and the best plan so far is verified and
  /// returned, marked interrupted. Null: none.
  const std::atomic<bool>* stop = nullptr;
};

/// Refuses a time limit that is not a number of seconds in (0, 1e6] (InputError naming --time-limit).
void checkTimeLimit(std::optional<double> seconds);

/// Refuses options that contradict each other (InputError naming them): a time limit that is
/// not a positive number, `--improve` with auto (auto spends the time limit).
void checkPlanRequest(const PlanRequest& request);

/// The pipeline with its solver loaded once (a neural model is read when it is made), for
/// planning many scenarios warm. const and thread-safe: threads may plan with one Planner.
class Planner {
 public:
  /// Throws InputError for an unknown solver or a model that does not load.
  explicit Planner(PlanRequest request);
  /// The verified plan of `problem` (request.options.seed is replaced by `seed`). `stop`, when
  /// given, is this call's stop request in place of the request's. The time limit counts from
  /// `startedAt` (default: now): `plan` starts it before the scenario is read, so that reading,
  /// validating and preparing it (round no-fly zones at large N, a share) are within the limit.
  Plan plan(const ProblemData& problem, std::uint64_t seed, const std::atomic<bool>* stop = nullptr,
            std::optional<std::chrono::steady_clock::time_point> startedAt = std::nullopt) const;
  const PlanRequest& request() const { return request_; }

 private:
  PlanRequest request_;
  PreparedSolver solver_;  ///< empty for auto (its starts are built in)
};

/// The verified plan of `request` for `problem` (its scenario); Plan::computeMs counts the
/// whole planning, verification included. Throws InputError for bad options,
/// std::logic_error if the verifier rejects a plan (a solver bug).
Plan planProblem(const ProblemData& problem, const PlanRequest& request);

}  // namespace autowpt::planning
