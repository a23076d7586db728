// The classical planners at scale: median wall time of `nearest` and
// `savings` on paper-preset fields of N IoTDs (generated in memory, seed 1 … R), the plan
// verified, and the process's peak resident memory after each size.
//
//   bench_scale [--runs R] [--nearest N]... [--savings N]... [--read N]...
//
// Defaults: nearest at N = 100 000 and 1 000 000, savings at N = 10 000, reading the scenario
// JSON of 1 000 000 IoTDs (what `plan` does before solving), 3 runs each.
// Targets: nearest at 1 000 000 ≤ 10 s, savings at 10 000 ≤ 2 s (SearchSpeedBenchmark has
// the local search).

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <vector>

#include "BenchOptions.h"
#include "BenchStatistics.h"
#include "generate/Generator.h"
#include "heuristics/NearestNeighbour.h"
#include "heuristics/Savings.h"
#include "io/ScenarioJson.h"
#include "system/Verifier.h"

using namespace autowpt;

namespace {

using bench::median;

double peakResidentMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // kB on Linux
}

void measure(const char* solver, std::size_t n, int runs, const std::function<Plan(const ProblemData&)>& plan) {
  std::vector<double> seconds;
  std::size_t uavs = 0;
  for (int run = 1; run <= runs; ++run) {
    auto settings = generate::paperPreset();
    settings.n = n;
    const Scenario s = generate::generateScenario(settings, static_cast<std::uint64_t>(run));
    const ProblemData problem(s);
    const auto start = std::chrono::steady_clock::now();
    const Plan p = plan(problem);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    if (!verifyPlan(s, p).ok()) {
      fmt::print(stderr, "{} N = {}: the plan does not verify\n", solver, n);
      std::exit(1);
    }
    uavs = p.routes.size();
  }
  fmt::print("{:>8} {:>9} {:>5} {:>12.3f} {:>8} {:>14.0f}\n", solver, n, runs, median(seconds), uavs, peakResidentMb());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  std::vector<std::size_t> nearest, savings, read;
  bench::BenchOptions commandLine;
  commandLine.option("--runs", runs)
      .action("--nearest", [&](const std::string& v) { nearest.push_back(bench::parseCount(v)); })
      .action("--savings", [&](const std::string& v) { savings.push_back(bench::parseCount(v)); })
      .action("--read", [&](const std::string& v) { read.push_back(bench::parseCount(v)); });
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  if (nearest.empty() && savings.empty() && read.empty()) {
    nearest = {100000, 1000000};
    savings = {10000};
    read = {1000000};
  }
  fmt::print("{:>8} {:>9} {:>5} {:>12} {:>8} {:>14}\n", "solver", "N", "runs", "median (s)", "UAVs", "peak RSS (MB)");
  for (std::size_t n : nearest) measure("nearest", n, runs, [](const ProblemData& p) { return heuristics::solveNearestNeighbour(p); });
  for (std::size_t n : savings) measure("savings", n, runs, [](const ProblemData& p) { return heuristics::solveSavings(p); });
  // Reading: the scenario written as JSON and parsed back (duplicate-key check, validation).
  for (std::size_t n : read) {
    std::vector<double> seconds;
    for (int run = 1; run <= runs; ++run) {
      auto settings = generate::paperPreset();
      settings.n = n;
      const std::string text = io::writeScenarioJson(generate::generateScenario(settings, static_cast<std::uint64_t>(run)));
      const auto start = std::chrono::steady_clock::now();
      const Scenario s = io::readScenarioJson(text, "bench.json");
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (s.iotds.size() != n) std::exit(1);
    }
    fmt::print("{:>8} {:>9} {:>5} {:>12.3f} {:>8} {:>14.0f}\n", "read", n, runs, median(seconds), "-", peakResidentMb());
  }
  return 0;
}
