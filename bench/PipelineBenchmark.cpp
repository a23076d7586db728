// The auto portfolio's rule, chosen on tuning scenarios (never on bench/eval-set): for each N,
// time limit and savings share, the mean gap of auto's plans to the best plan any setting found
// for the same instance, warm (in process), one thread.
//
//   bench_pipelines [--sizes 100,500,1000,2000] [--instances K] [--seed S] [--limits-x 1,2]
//                   [--limits SECONDS,…] [--shares 0,0.15,0.3,0.5] [--threads T]
//   bench_pipelines --calibrate-savings [--sizes …] [--instances K] [--threads T]
//
// The limits are multiples (--limits-x) of auto's default limit at each N, or (--limits) the
// same seconds at every N. Instances: paper
// preset, seeds S, S + 1, … (default 600000, apart from the evaluation set's 900001 on and the
// trainers' seeds). Share 0 is the nearest-neighbour start alone. Every plan passes the
// verifier. Prints one row per N, limit and share: mean gap ± standard deviation, the paired
// difference to the first share listed (mean over the instances ± its standard error), the
// mean time the plan took against its limit, and how many instances each share was best on.
//
// --calibrate-savings measures instead what auto's savings cost model predicts
// (AutoOptions::savingsSecondsPerIotd and savingsSecondsPerIotdShape): for each N and shape
// stride, the median seconds of the savings start over the instances (each timed three times),
// those seconds per IoTD and shape (its fixed part included), and the model's figure for the
// same start. Every start passes the verifier.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <vector>

#include "BenchOptions.h"
#include "BenchStatistics.h"
#include "generate/Generator.h"
#include "generate/Presets.h"
#include "heuristics/Savings.h"
#include "planning/Pipeline.h"
#include "stats/Statistics.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {

/// The savings start's seconds against the cost model's, per N and stride (--calibrate-savings).
int calibrateSavings(const std::vector<std::size_t>& sizes, std::size_t instances, std::size_t seed, int threads) {
  const planning::AutoOptions model;
  fmt::print("| N | stride | shapes | seconds (median) | seconds / (IoTD · shape) | the model's seconds |\n|---|---|---|---|---|---|\n");
  for (std::size_t n : sizes) {
    generate::GeneratorSettings settings = generate::paperPreset();
    settings.n = n;
    for (std::size_t stride : {1, 2, 4, 8, 16, 30}) {
      const std::size_t shapes = heuristics::savingsShapeCount(n, stride);
      std::vector<double> seconds;
      for (std::size_t k = 0; k < instances; ++k) {
        const Scenario scenario = generate::generateScenario(settings, seed + k);
        const ProblemData problem(scenario);
        for (int repeat = 0; repeat < 3; ++repeat) {
          const auto begin = std::chrono::steady_clock::now();
          const Plan plan = heuristics::solveSavings(problem, static_cast<std::size_t>(std::max(0, threads)), stride);
          seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
          if (!verifyPlan(scenario, plan).ok()) {
            std::cerr << "bench_pipelines: a savings start the verifier rejects\n";
            return 3;
          }
        }
      }
      const double measured = bench::median(seconds);
      const double predicted = model.savingsSecondsPerIotd * static_cast<double>(n) +
                               model.savingsSecondsPerIotdShape * static_cast<double>(n * shapes) / std::max(1, threads);
      fmt::print("| {} | {} | {} | {:.4f} | {:.2e} | {:.4f} |\n", n, stride, shapes, measured,
                 measured * std::max(1, threads) / static_cast<double>(n * shapes), predicted);
      std::cout << std::flush;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string sizes = "100,500,1000,2000", limitsX = "1,2", limits, shares = "0,0.15,0.3,0.5";
  std::size_t instances = 10, seed = 600000;
  int threads = 1;
  bool calibrate = false;
  bench::BenchOptions commandLine;
  commandLine.option("--sizes", sizes)
      .option("--instances", instances)
      .option("--seed", seed)
      .option("--limits-x", limitsX)
      .option("--limits", limits)
      .option("--shares", shares)
      .option("--threads", threads)
      .flag("--calibrate-savings", calibrate);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  if (instances == 0) {
    std::cerr << "bench_pipelines: --instances: must be at least 1\n";
    return 2;
  }
  const auto sizeList = bench::parseList<std::size_t>(sizes, bench::parseCount);
  if (calibrate) return calibrateSavings(sizeList, instances, seed, threads);
  const auto limitList = bench::parseList<double>(limits.empty() ? limitsX : limits, bench::parseReal);
  const auto shareList = bench::parseList<double>(shares, bench::parseReal);

  fmt::print("| N | limit (s) | savings share | gap to the best setting | against the first share (± SE) | seconds / limit | best on |\n"
             "|---|---|---|---|---|---|---|\n");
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
        std::vector<double> gaps(instances), paired(instances);
        double time = 0.0;
        for (std::size_t k = 0; k < instances; ++k) {
          gaps[k] = 100.0 * (energy[s][k] / best[k] - 1.0);
          paired[k] = 100.0 * (energy[s][k] / energy[0][k] - 1.0);
          time += seconds[s][k];
        }
        const stats::Summary gap = stats::summarize(gaps), difference = stats::summarize(paired);
        fmt::print("| {} | {:g} | {:g} | +{:.2f} ± {:.2f} % | {:+.2f} ± {:.2f} | {:.2f} | {} of {} |\n", n, limit, shareList[s], gap.mean,
                   gap.std, difference.mean, difference.std / std::sqrt(static_cast<double>(instances)),
                   time / static_cast<double>(instances) / limit, bestOn[s], instances);
      }
      std::cout << std::flush;
    }
  }
  return 0;
}
