// No-fly zones in planning (issue 48): what preparing a scenario with zones costs (the oracle,
// the depot's way to every IoTD, and validation with ProblemData as a plan pays them, cold) and
// its memory, against N and the zones' corners; and, with --plan, the wall time of one `auto`
// plan at its default time limit (preparation, planning, pricing), how many flown distances it
// read, and how close it gets to its own long run (--long S; 0: none), with the zones and without.
//
// Scenarios: the paper preset (1 km square, depot in a corner) with N IoTDs (seed --seed), and
// --zones random star-shaped zones of 8–60 corners each (or --corners K for all), 1.5–5 % of the
// side across, anywhere but over the depot; IoTDs inside a zone or within the clearance are
// dropped (the row says how many are left). One thread; medians of --repeats preparations.
//
//   bench_zoned_planning [--n 1000,10000] [--zones 30,100] [--corners 0] [--clearance 5]
//                        [--repeats 3] [--seed 48] [--plan] [--long 60] [--write DIR]
//
// --write DIR saves each scenario as DIR/zoned-N-Z-sSEED.json (to time `autowpt plan` on it).
//
// Rows: N left, zones, total corners, oracle candidates, oracle (s) and depot row (s) (medians,
// each a fresh oracle), prepare (s) (validateScenario and ProblemData, once), table (s) (every
// pair at once, as the decoders' masks ask, from a fresh ProblemData), peak resident memory (MB); with --plan: auto's default limit, the plan's wall time and the pairs a stop it
// kept, its energy, the long run's, the gap, and the same three without the zones.

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "BenchOptions.h"
#include "generate/Generator.h"
#include "geometry/ClearPaths.h"
#include "geometry/FlightDistances.h"
#include "io/FileText.h"
#include "io/ScenarioJson.h"
#include "planning/Pipeline.h"
#include "system/Plan.h"

using namespace autowpt;

namespace {

using Clock = std::chrono::steady_clock;

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

double seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// `count` random star-shaped zones in the 1 km square, none within the clearance of the depot.
std::vector<NoFlyZone> randomZones(int count, int corners, double clearance, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<NoFlyZone> zones;
  while (static_cast<int>(zones.size()) < count) {
    const int k = corners > 0 ? corners : 8 + static_cast<int>(u(rng) * 53);
    const double cx = u(rng) * 1000, cy = u(rng) * 1000, r = 15 + 35 * u(rng);
    NoFlyZone z;
    z.name = fmt::format("zone {}", zones.size() + 1);
    for (int i = 0; i < k; ++i) {
      const double angle = 2 * M_PI * (i + 0.3 * u(rng)) / k, radius = r * (0.6 + 0.4 * u(rng));
      z.outer.push_back({cx + radius * std::cos(angle), cy + radius * std::sin(angle)});
    }
    if (geometry::zoneDefect(z).empty() && geometry::distanceToZone({0, 0}, z) > clearance + 1) zones.push_back(std::move(z));
  }
  return zones;
}

double autoEnergy(const ProblemData& problem, std::optional<double> limit) {
  planning::PlanRequest request;
  request.options.seed = 1;
  request.timeLimitSeconds = limit;
  return evaluatePlan(problem, planning::planProblem(problem, request)).totalEnergyJ;
}

/// One default `auto` plan from a validated scenario, as `plan` makes it: its wall time (the
/// ProblemData included), its energy and the flown distances it kept a stop.
struct TimedPlan {
  double seconds, energyJ, pairsPerStop;
};
TimedPlan timedAutoPlan(const Scenario& s) {
  const auto start = Clock::now();
  const ProblemData problem(s);
  const double energy = autoEnergy(problem, std::nullopt);
  const double wall = seconds(start);
  const double kept = problem.flights() ? static_cast<double>(problem.flights()->keptPairs()) : 0.0;
  return {wall, energy, kept / static_cast<double>(std::max<std::size_t>(1, s.iotds.size()))};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {1000, 10000}, zoneCounts = {30, 100};
  int corners = 0, repeats = 3;
  std::size_t seed = 48;
  double clearance = 5.0, longS = 60.0;
  bool plan = false;
  std::string writeTo;
  bench::BenchOptions commandLine;
  commandLine.action("--n", [&](const std::string& v) { sizes = bench::parseList(v, &bench::parseInt); })
      .action("--zones", [&](const std::string& v) { zoneCounts = bench::parseList(v, &bench::parseInt); })
      .option("--corners", corners)
      .option("--clearance", clearance)
      .option("--repeats", repeats)
      .option("--seed", seed)
      .option("--long", longS)
      .option("--write", writeTo)
      .flag("--plan", plan);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  fmt::print("{:>6} {:>6} {:>8} {:>11} {:>11} {:>14} {:>12} {:>9} {:>8}", "N", "zones", "corners", "candidates", "oracle (s)",
             "depot row (s)", "prepare (s)", "table (s)", "peak MB");
  if (plan)
    fmt::print(" {:>9} {:>9} {:>10} {:>12} {:>12} {:>7} {:>12} {:>12} {:>7}", "limit (s)", "plan (s)", "pairs/stop", "auto (J)", "long (J)",
               "gap", "bare auto", "bare long", "gap");
  fmt::print("\n");
  for (int n : sizes)
    for (int count : zoneCounts) {
      generate::GeneratorSettings settings = generate::paperPreset();
      settings.n = static_cast<std::size_t>(n);
      Scenario s = generate::generateScenario(settings, seed);
      std::mt19937_64 rng(seed);
      s.noFlyZones = randomZones(count, corners, clearance, rng);
      s.clearanceM = clearance;
      std::vector<Iotd> kept;
      for (const Iotd& d : s.iotds) {
        bool clear = true;
        for (const NoFlyZone& z : s.noFlyZones) clear = clear && geometry::distanceToZone(d.position, z) >= clearance;
        if (clear) kept.push_back(d);
      }
      s.iotds = kept;
      // And those the zones wall in (random zones overlap into closed rings now and then).
      {
        std::vector<Point> stops;
        for (const Iotd& d : s.iotds) stops.push_back(d.position);
        const std::vector<double> reach = geometry::ClearPaths(s.noFlyZones, s.clearanceM).distancesFrom(s.depot, stops);
        kept.clear();
        for (std::size_t i = 0; i < s.iotds.size(); ++i)
          if (std::isfinite(reach[i])) kept.push_back(s.iotds[i]);
        s.iotds = kept;
      }
      if (!writeTo.empty()) io::writeTextFile(fmt::format("{}/zoned-{}-{}-s{}.json", writeTo, n, count, seed), io::writeScenarioJson(s));
      std::size_t totalCorners = 0;
      for (const NoFlyZone& z : s.noFlyZones) totalCorners += z.outer.size();

      std::vector<double> oracleS, rowS;
      std::size_t candidates = 0;
      std::vector<Point> iotdPositions;
      for (const Iotd& d : s.iotds) iotdPositions.push_back(d.position);
      for (int r = 0; r < repeats; ++r) {
        auto start = Clock::now();
        const geometry::ClearPaths oracle(s.noFlyZones, s.clearanceM);
        oracleS.push_back(seconds(start));
        candidates = oracle.candidates().size();
        start = Clock::now();
        oracle.distancesFrom(s.depot, iotdPositions);
        rowS.push_back(seconds(start));
      }
      // As a plan pays it: the shared oracle, the depot's row (validation's walled-in check, kept
      // for ProblemData), the checks.
      auto start = Clock::now();
      validateScenario(s, "bench");
      const ProblemData prepared(s);
      const double prepareS = seconds(start);
      // Every pair at once, as the decoders' masks ask (and as planners did before pairs were
      // found as asked): a fresh ProblemData, so none is known yet.
      start = Clock::now();
      {
        const ProblemData fresh(s);
        if (fresh.flights()) fresh.flights()->prepareEveryPair();
      }
      const double tableS = seconds(start);
      fmt::print("{:>6} {:>6} {:>8} {:>11} {:>11.3f} {:>14.3f} {:>12.3f} {:>9.3f} {:>8.0f}", s.iotds.size(), count, totalCorners, candidates,
                 median(oracleS), median(rowS), prepareS, tableS, peakRssMb());
      if (plan) {
        const TimedPlan quick = timedAutoPlan(s);
        Scenario bare = s;
        bare.noFlyZones.clear();
        const ProblemData bareProblem(bare);
        const double bareQuick = autoEnergy(bareProblem, std::nullopt);
        fmt::print(" {:>9.2f} {:>9.2f} {:>10.1f} {:>12.1f}", planning::defaultTimeLimitSeconds(s.iotds.size()), quick.seconds,
                   quick.pairsPerStop, quick.energyJ);
        if (longS > 0) {
          const double slow = autoEnergy(prepared, longS), bareSlow = autoEnergy(bareProblem, longS);
          fmt::print(" {:>12.1f} {:>6.2f}% {:>12.1f} {:>12.1f} {:>6.2f}%", slow, 100.0 * (quick.energyJ / slow - 1.0), bareQuick, bareSlow,
                     100.0 * (bareQuick / bareSlow - 1.0));
        } else {
          fmt::print(" {:>12} {:>7} {:>12.1f} {:>12} {:>7}", "-", "-", bareQuick, "-", "-");
        }
      }
      fmt::print("\n");
      std::fflush(stdout);
    }
  return 0;
}
