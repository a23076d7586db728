// Classical quality on CVRPLIB X instances against their best known solutions (BKS).
//
//   bench_cvrplib [--budget SECONDS | --iterations K] [--seeds S] [--tuning N | --tuning-paper N | --tuning-x N] [--neighbours K]
//                 [--swapstar-neighbours K] [--removed MIN,MAX] [--threshold T] [--ruin related|strings|mixed]
//                 [--neighbours-early K] [--spread F] [--restart-after F] [--elite K]
//                 [FILE.vrp]...
//
// --tuning N instead plans CVRP-like scenarios of N IoTDs (the paper preset's field, no battery
// limit, storage for about 20 IoTDs' data, as X-n1001 has 23 customers a route; scenario seeds
// 101…103, improver seeds 1 … S), which have no BKS: the set on which the improver's settings
// are chosen, so that the X instances stay a report. Prints their distances and the mean.
// --tuning-paper N: the paper preset itself (few long, battery-bound routes), energies printed.
// --tuning-x N: the cvrp-x preset (the X set's classes: integer grid, rounded distances, depot
// and customer kinds drawn by the seed) with routes of 23 customers as X-n1001-k43's, scenario
// seeds 101…106: the X instances' own kind of field, still never one of them. --set KEY=VALUE
// (repeatable) fixes the generator's kinds there, e.g. X-n1001-k43's own class: --set
// cvrp.depot=random --set cvrp.customers=random --set cvrp.demand=small-wide.
//
// For each file (default: bench/data/cvrplib/X-n{101,502,1001}-*.vrp) and improver seeds
// 1 … S: `savings --improve SECONDS` (the CLI's pipeline: savings, then improvePlan with that
// seed), verified, and its distance — CVRPLIB rounds each edge to an integer, so the total
// distance is the CVRP objective — compared with the instance's BKS. Prints the mean and the
// best gap, the iterations and the seconds the improver used, and the seconds to its first local
// optimum (savings excluded). --iterations K runs K perturbations instead of the budget: the
// same work on any machine, so its seconds compare the search's speed (X instances only).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "ImproverFlags.h"
#include "generate/Generator.h"
#include "heuristics/Savings.h"
#include "io/Cvrplib.h"
#include "io/FileText.h"
#include "search/Improver.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {

/// Best known solutions from CVRPLIB (http://vrp.galgos.inf.puc-rio.br), proven optimal for all three.
const std::map<std::string, double> kBestKnown = {{"X-n101-k25", 27591}, {"X-n502-k39", 69226}, {"X-n1001-k43", 72355}};

}  // namespace

int main(int argc, char** argv) {
  double budget = 10.0;
  int seeds = 3;
  std::vector<std::string> files;
  std::size_t tuningN = 0;
  bool tuningPaper = false, tuningX = false;
  std::size_t perturbations = 0;    // > 0: that many perturbations instead of the time budget
  std::vector<std::string> overrides;  // --set KEY=VALUE on the tuning fields' generator settings
  search::ImproveOptions improver;  // the improver's defaults unless a flag changes them
  improver.timeLimitSeconds = budget;
  bench::BenchOptions commandLine;
  commandLine.option("--budget", budget)
      .option("--seeds", seeds)
      .option("--tuning", tuningN)
      .action("--tuning-paper", [&](const std::string& v) { tuningN = bench::parseCount(v), tuningPaper = true; })
      .action("--tuning-x", [&](const std::string& v) { tuningN = bench::parseCount(v), tuningX = true; })
      .option("--neighbours-early", improver.neighboursEarly)
      .option("--swapstar-neighbours", improver.moves.swapStarNeighbours)
      .option("--iterations", perturbations)
      .action("--set", [&](const std::string& v) { overrides.push_back(v); })
      .action("--removed", [&](const std::string& v) {
        const std::vector<int> range = bench::parseList(v, &bench::parseInt);
        if (range.size() != 2) throw std::invalid_argument("'" + v + "' is not MIN,MAX");
        improver.minRemoved = range[0], improver.maxRemoved = range[1];
      })
      .files(files);
  bench::addImproverOptions(commandLine, improver);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  if (tuningN > 0) {
    fmt::print("savings --improve {} s on CVRP-like N = {}, improver seeds 1…{}\n{:<10} {:>14} {:>11}\n", budget, tuningN, seeds,
               "seed", tuningPaper ? "energy (J)" : "distance (m)", "iterations");
    double total = 0.0;
    int runs = 0;
    const std::vector<std::uint64_t> scenarioSeeds =
        tuningX ? std::vector<std::uint64_t>{101, 102, 103, 104, 105, 106} : std::vector<std::uint64_t>{101, 102, 103};
    for (const std::uint64_t scenarioSeed : scenarioSeeds) {
      auto settings = tuningX ? generate::cvrpXPreset() : generate::paperPreset();
      settings.n = tuningN;
      if (tuningX) {
        generate::applyOverride(settings, "cvrp.route_size=23");
        for (const std::string& assignment : overrides) generate::applyOverride(settings, assignment);
      } else if (!tuningPaper) {
        settings.uav.batteryMah = INFINITY;
        settings.uav.storageMb = 20.0 * 0.5 * (settings.dataMbMin + settings.dataMbMax);
      }
      const Scenario scenario = generate::generateScenario(settings, scenarioSeed);
      const ProblemData problem(scenario);
      const Plan start = heuristics::solveSavings(problem);
      for (int seed = 1; seed <= seeds; ++seed) {
        search::ImproveOptions options = improver;
        options.timeLimitSeconds = budget;
        options.seed = static_cast<std::uint64_t>(seed);
        search::ImproveStats stats;
        const Plan plan = search::improvePlan(problem, start, options, &stats);
        if (!verifyPlan(scenario, plan).ok()) return 1;
        const double value = tuningPaper ? stats.finalEnergyJ : evaluatePlan(problem, plan).totalDistanceM;
        total += value;
        ++runs;
        fmt::print("{:<10} {:>14.1f} {:>11}\n", fmt::format("{}/{}", scenarioSeed, seed), value, stats.iterations);
      }
    }
    fmt::print("mean {:.1f}\n", total / runs);
    return 0;
  }
  if (files.empty())
    for (const char* name : {"X-n101-k25", "X-n502-k39", "X-n1001-k43"})
      files.push_back(fmt::format("{}/cvrplib/{}.vrp", AUTOWPT_BENCH_DATA, name));

  fmt::print("savings --improve {} s, improver seeds 1…{}\n", budget, seeds);
  fmt::print("{:<14} {:>8} {:>10} {:>10} {:>10} {:>10} {:>11} {:>9} {:>10}\n", "instance", "BKS", "mean", "mean gap", "best gap",
             "worst gap", "iterations", "seconds", "1st opt s");
  for (const std::string& file : files) {
    const Scenario scenario = io::readScenarioCvrplib(io::readTextFile(file), file);
    const ProblemData problem(scenario);
    const Plan start = heuristics::solveSavings(problem);
    const std::string name = std::filesystem::path(file).stem().string();
    const auto bks = kBestKnown.find(name);
    std::vector<double> distances, iterations, seconds, optimumSeconds;
    for (int seed = 1; seed <= seeds; ++seed) {
      search::ImproveOptions options = improver;
      options.timeLimitSeconds = perturbations > 0 ? 0.0 : budget;
      if (perturbations > 0) options.maxIterations = perturbations;
      options.seed = static_cast<std::uint64_t>(seed);
      search::ImproveStats stats;
      const Plan plan = search::improvePlan(problem, start, options, &stats);
      if (!verifyPlan(scenario, plan).ok()) {
        fmt::print(stderr, "{}: seed {} gave a plan the verifier rejects\n", name, seed);
        return 1;
      }
      distances.push_back(evaluatePlan(problem, plan).totalDistanceM);
      iterations.push_back(static_cast<double>(stats.iterations));
      seconds.push_back(stats.seconds);
      optimumSeconds.push_back(stats.secondsToLocalOptimum);
    }
    const double mean = std::accumulate(distances.begin(), distances.end(), 0.0) / distances.size();
    const double reference = bks == kBestKnown.end() ? NAN : bks->second;
    auto gap = [&](double d) { return 100.0 * (d / reference - 1.0); };
    fmt::print("{:<14} {:>8.0f} {:>10.1f} {:>9.2f}% {:>9.2f}% {:>9.2f}% {:>11.0f} {:>9.2f} {:>10.2f}\n", name, reference, mean, gap(mean),
               gap(*std::min_element(distances.begin(), distances.end())), gap(*std::max_element(distances.begin(), distances.end())),
               std::accumulate(iterations.begin(), iterations.end(), 0.0) / iterations.size(),
               std::accumulate(seconds.begin(), seconds.end(), 0.0) / seconds.size(),
               std::accumulate(optimumSeconds.begin(), optimumSeconds.end(), 0.0) / optimumSeconds.size());
  }
  return 0;
}
