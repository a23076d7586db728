// The auto portfolio's rule, chosen on tuning scenarios (never on bench/eval-set): for each N,
// time limit and savings share, the mean gap of auto's plans to the best plan any setting found
// for the same instance, warm (in process), one thread.
//
//   bench_pipelines [--sizes 100,500,1000,2000] [--instances K] [--seed S] [--limits-x 1,2]
//                   [--limits SECONDS,…] [--shares 0,0.15,0.3,0.5] [--threads T]
//
// The limits are multiples (--limits-x) of auto's default limit at each N, or (--limits) the
// same seconds at every N. Instances: paper
// preset, seeds S, S + 1, … (default 600000, apart from the evaluation set's 900001 on and the
// trainers' seeds). Share 0 is the nearest-neighbour start alone. Every plan passes the
// verifier. Prints one row per N, limit and share: mean gap ± standard deviation, the mean time
// the plan took against its limit, and how many instances each share was best on.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <vector>

#include "BenchOptions.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "planning/Pipeline.h"
#include "system/Verifier.h"

using namespace autowpt;

int main(int argc, char** argv) {
  std::string sizes = "100,500,1000,2000", limitsX = "1,2", limits, shares = "0,0.15,0.3,0.5";
  std::size_t instances = 10, seed = 600000;
  int threads = 1;
  bench::BenchOptions commandLine;
  commandLine.option("--sizes", sizes)
      .option("--instances", instances)
      .option("--seed", seed)
      .option("--limits-x", limitsX)
      .option("--limits", limits)
      .option("--shares", shares)
      .option("--threads", threads);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  const auto sizeList = bench::parseList<std::size_t>(sizes, bench::parseCount);
  const auto limitList = bench::parseList<double>(limits.empty() ? limitsX : limits, bench::parseReal);
  const auto shareList = bench::parseList<double>(shares, bench::parseReal);

  fmt::print("| N | limit (s) | savings share | gap to the best setting | seconds / limit | best on |\n|---|---|---|---|---|---|\n");
  for (std::size_t n : sizeList) {
    generate::GeneratorSettings settings = generate::paperPreset();
    settings.n = n;
    for (double x : limitList) {
      const double limit = limits.empty() ? x * planning::defaultTimeLimitSeconds(n) : x;
      // energy[share][instance]
      std::vector<std::vector<double>> energy(shareList.size(), std::vector<double>(instances));
      std::vector<std::vector<double>> seconds(shareList.size(), std::vector<double>(instances));
      for (std::size_t k = 0; k < instances; ++k) {
        const Scenario scenario = generate::generateScenario(settings, seed + k);
        const ProblemData problem(scenario);
        for (std::size_t s = 0; s < shareList.size(); ++s) {
          planning::PlanRequest request;
          request.solver = "auto";
          request.options.threads = threads;
          request.timeLimitSeconds = limit;
          request.portfolio.savingsShare = shareList[s];
          const Plan plan = planning::planProblem(problem, request);
          if (!verifyPlan(scenario, plan).ok()) {
            std::cerr << "bench_pipelines: a plan the verifier rejects\n";
            return 3;
          }
          energy[s][k] = evaluatePlan(problem, plan).totalEnergyJ;
          seconds[s][k] = plan.computeMs / 1000.0;
        }
      }
      std::vector<int> bestOn(shareList.size(), 0);
      std::vector<double> best(instances, std::numeric_limits<double>::infinity());
      for (std::size_t k = 0; k < instances; ++k)
        for (std::size_t s = 0; s < shareList.size(); ++s) best[k] = std::min(best[k], energy[s][k]);
      for (std::size_t k = 0; k < instances; ++k)
        for (std::size_t s = 0; s < shareList.size(); ++s)
          if (energy[s][k] <= best[k] * (1 + 1e-12)) ++bestOn[s];
      for (std::size_t s = 0; s < shareList.size(); ++s) {
        double mean = 0.0, square = 0.0, time = 0.0;
        for (std::size_t k = 0; k < instances; ++k) {
          const double gap = 100.0 * (energy[s][k] / best[k] - 1.0);
          mean += gap;
          square += gap * gap;
          time += seconds[s][k];
        }
        mean /= static_cast<double>(instances);
        const double var = instances > 1 ? (square - static_cast<double>(instances) * mean * mean) / static_cast<double>(instances - 1) : 0.0;
        fmt::print("| {} | {:g} | {:g} | +{:.2f} ± {:.2f} % | {:.2f} | {} of {} |\n", n, limit, shareList[s], mean,
                   std::sqrt(std::max(0.0, var)), time / static_cast<double>(instances) / limit, bestOn[s], instances);
      }
      std::cout << std::flush;
    }
  }
  return 0;
}
