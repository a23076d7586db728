// Time for the local search to reach its first local optimum from a savings plan.
//
//   bench_search_speed [--runs R] [--n N]... [--budget SECONDS]
//
// For each N (default 500 and 2000) and seeds 1 … R: generate a paper-preset scenario, build
// the savings plan, then time improvePlan to the first local optimum. Prints medians. With
// --budget B, also how long improvePlan with a B-second budget (`--improve B`) really took:
// every descent checks the clock, so it must stay within 10 % of B at any N.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "BenchOptions.h"
#include "BenchStatistics.h"
#include "generate/Generator.h"
#include "heuristics/Savings.h"
#include "search/Improver.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {
using bench::median;
}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  double budget = 0.0;
  std::vector<std::size_t> sizes;
  bench::BenchOptions commandLine;
  commandLine.option("--runs", runs)
      .action("--n", [&](const std::string& v) { sizes.push_back(bench::parseCount(v)); })
      .option("--budget", budget);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  if (sizes.empty()) sizes = {500, 2000};
  fmt::print("{:>6} {:>5} {:>16} {:>16} {:>12} {:>18}\n", "N", "runs", "savings (s)", "to LO (s)", "LO gain",
             budget > 0.0 ? fmt::format("--improve {} (s)", budget) : "");
  for (std::size_t n : sizes) {
    std::vector<double> savingsSeconds, searchSeconds, gains, budgetSeconds;
    for (int seed = 1; seed <= runs; ++seed) {
      auto settings = generate::paperPreset();
      settings.n = n;
      const Scenario scenario = generate::generateScenario(settings, static_cast<std::uint64_t>(seed));
      const ProblemData problem(scenario);
      auto start = std::chrono::steady_clock::now();
      const Plan savings = heuristics::solveSavings(problem);
      savingsSeconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      search::ImproveStats stats;
      const Plan improved = search::improvePlan(problem, savings, search::ImproveOptions{}, &stats);
      searchSeconds.push_back(stats.secondsToLocalOptimum);
      gains.push_back(1.0 - stats.localOptimumEnergyJ / stats.initialEnergyJ);
      if (!verifyPlan(scenario, improved).ok()) return 1;
      if (budget > 0.0) {
        search::ImproveOptions timed;
        timed.timeLimitSeconds = budget;
        search::ImproveStats timedStats;
        if (!verifyPlan(scenario, search::improvePlan(problem, savings, timed, &timedStats)).ok()) return 1;
        budgetSeconds.push_back(timedStats.seconds);
      }
    }
    fmt::print("{:>6} {:>5} {:>16.3f} {:>16.3f} {:>11.2f}% {:>18}\n", n, runs, median(savingsSeconds), median(searchSeconds),
               100.0 * median(gains), budget > 0.0 ? fmt::format("{:.3f}", median(budgetSeconds)) : "");
  }
  return 0;
}
