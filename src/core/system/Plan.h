#pragma once
// Plans (docs/system-model.md, docs/file-formats.md): which IoTDs each UAV serves and in what order, and the full report of
// what such a plan costs, as written to and read from plan files.

#include <optional>
#include <string>
#include <vector>

#include "system/ProblemData.h"

namespace autowpt {

/// One UAV's route: IoTD indices (into Scenario::iotds) in visiting order, depot → … → depot.
struct Route {
  std::vector<std::size_t> iotds;
  bool operator==(const Route&) const = default;
};

/// What a solver produces.
struct Plan {
  std::vector<Route> routes;
  std::string solver;
  std::string model;        ///< model file for neural solvers, empty otherwise
  double computeMs = 0.0;   ///< wall time the solver took
  /// The planning's wall-clock limit (`--time-limit`), when it had one.
  std::optional<double> timeLimitS;
  /// The search ended at a stop request (Ctrl-C, SIGTERM): the best plan found so far.
  bool interrupted = false;
};

struct StopReport {
  std::size_t iotd = 0;
  double wptSeconds = 0.0;
  double collectSeconds = 0.0;
  double energyJ = 0.0;
};

struct RouteReport {
  int uav = 0;               ///< 1-based UAV number
  std::vector<StopReport> stops;
  double distanceM = 0.0;
  double energyJ = 0.0;      ///< P^F·L/v + Σ e_i
  double dataMb = 0.0;
  double durationS = 0.0;    ///< L/v + Σ (T^E + T^C)
  /// The return time, the UAV leaving at t = 0 (= durationS); a plan file may leave it out.
  std::optional<double> makespanS;
  /// Round no-fly zones: per leg k (k < stops.size() arrives at stop k, the last returns to the
  /// depot) the waypoints flown strictly between its ends, empty where it is straight. Empty
  /// altogether where every leg is straight.
  std::vector<std::vector<Point>> via;
  /// The waypoints of leg k (none when straight).
  const std::vector<Point>& viaOf(std::size_t leg) const;
};

/// Every figure of a plan file; what evaluatePlan computes and what a plan file claims.
struct PlanReport {
  std::string scenarioName;
  std::string solver;
  std::string model;
  int uavCount = 0;
  double totalEnergyJ = 0.0;
  double flightEnergyJ = 0.0;
  double hoverEnergyJ = 0.0;
  double totalDistanceM = 0.0;
  double computeMs = 0.0;
  std::optional<double> timeLimitS;  ///< as Plan's
  bool interrupted = false;          ///< as Plan's
  /// The longest route's return time: when the last UAV is back (all leave at t = 0); a plan
  /// file may leave it out.
  std::optional<double> makespanS;
  std::vector<RouteReport> routes;

  /// The plan itself (routes as IoTD index sequences), without the figures.
  Plan plan() const;
};

/// Length of depot → route → depot under the scenario's distance rule, metres.
double routeDistance(const ProblemData& problem, const std::vector<std::size_t>& iotds);

/// Computes every figure of `plan` from the scenario alone. Indices must be valid.
PlanReport evaluatePlan(const ProblemData& problem, const Plan& plan);

}  // namespace autowpt
