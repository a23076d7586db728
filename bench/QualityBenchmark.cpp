// Quality of the classical planners on bench/data against the reference figures there.
//
//   bench_quality [--data DIR] [--seconds S]
//
// Prints one row per file and solver: total energy, UAV count, gap to the reference
// (our energy / hgs_total_energy_j − 1) and seconds. Every plan passes the verifier first.

#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <map>

#include "BenchOptions.h"
#include "BenchScenarios.h"
#include "heuristics/NearestNeighbour.h"
#include "heuristics/Savings.h"
#include "io/ScenarioLoader.h"
#include "search/Improver.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {

struct Row {
  std::string solver;
  Plan plan;
  double seconds;
};

template <typename F>
Row timed(const std::string& solver, F&& run) {
  const auto start = std::chrono::steady_clock::now();
  Plan plan = run();
  return {solver, std::move(plan), std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

}  // namespace

int main(int argc, char** argv) {
  std::string data = AUTOWPT_BENCH_DATA;
  double seconds = 10.0;
  bench::BenchOptions commandLine;
  commandLine.option("--data", data).option("--seconds", seconds);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  fmt::print("{:<16} {:>5}  {:<26} {:>13} {:>5} {:>8} {:>8}\n", "file", "N", "solver", "energy (J)", "UAVs", "gap", "seconds");
  std::map<std::string, std::vector<double>> gaps;
  for (const bench::BenchScenario& entry : bench::benchScenarios(data)) {
    const Scenario scenario = io::loadScenario(entry.file);
    const ProblemData problem(scenario);
    const std::string& key = entry.key;
    const double hgs = entry.hgsEnergyJ;

    std::vector<Row> rows;
    rows.push_back(timed("nearest", [&] { return heuristics::solveNearestNeighbour(problem); }));
    rows.push_back(timed("savings", [&] { return heuristics::solveSavings(problem); }));
    const Plan savings = rows.back().plan;
    const double savingsSeconds = rows.back().seconds;
    search::ImproveOptions toLocalOptimum;
    rows.push_back(timed("savings --improve (LO)", [&] { return search::improvePlan(problem, savings, toLocalOptimum); }));
    rows.back().seconds += savingsSeconds;
    search::ImproveOptions timedImprove;
    timedImprove.timeLimitSeconds = seconds;
    rows.push_back(timed(fmt::format("savings --improve {:g}", seconds),
                         [&] { return search::improvePlan(problem, savings, timedImprove); }));
    rows.back().seconds += savingsSeconds;

    for (const Row& row : rows) {
      const Verification verification = verifyPlan(scenario, row.plan);
      if (!verification.ok()) {
        std::cerr << row.solver << " on " << key << ": " << verification.violations.front() << "\n";
        return 1;
      }
      const PlanReport report = evaluatePlan(problem, row.plan);
      const double gap = report.totalEnergyJ / hgs - 1.0;
      gaps[row.solver].push_back(gap);
      fmt::print("{:<16} {:>5}  {:<26} {:>13.1f} {:>5} {:>+7.2f}% {:>8.3f}\n", key, scenario.iotds.size(), row.solver,
                 report.totalEnergyJ, report.uavCount, 100.0 * gap, row.seconds);
    }
  }
  fmt::print("\nworst gap per solver:\n");
  for (const auto& [solver, list] : gaps)
    fmt::print("  {:<26} {:+.2f}%\n", solver, 100.0 * *std::max_element(list.begin(), list.end()));
  return 0;
}
