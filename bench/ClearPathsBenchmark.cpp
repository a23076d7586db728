// The no-fly zones' distance oracle (geometry/ClearPaths.h): how long it takes to prepare, how
// much memory it holds and how long a query around the zones takes, against the number of zones
// and their corners. Zones: random star-shaped polygons of 40–120 m in a 3 km square, at least
// 300 m apart (seed 1); queries: 200 pairs of random clear points; clearance 10 m. One thread.
//
//   bench_clear_paths [--zones 5,10,30] [--corners 8,30,60] [--queries 200] [--stops 1000] [--clearance 10]
//
// Prints one row per case: candidates, preparation (s), the median and worst query (ms), the
// share of queries that detour, the distance table of --stops random clear points (s: what a
// planner reads), the peak resident memory so far (MB).

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "BenchOptions.h"
#include "geometry/ClearPaths.h"

using namespace autowpt;
using namespace autowpt::geometry;

namespace {

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

/// `count` star-shaped zones of `corners` corners, well-formed and 300 m apart.
std::vector<Zone> randomZones(int count, int corners, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Zone> zones;
  for (int attempt = 0; static_cast<int>(zones.size()) < count && attempt < 100000; ++attempt) {
    const double cx = u(rng) * 3000, cy = u(rng) * 3000, r = 40 + 80 * u(rng);
    Zone z{fmt::format("zone {}", zones.size() + 1), {}, {}};
    for (int i = 0; i < corners; ++i) {
      const double angle = 2 * M_PI * (i + 0.3 * u(rng)) / corners, radius = r * (0.7 + 0.3 * u(rng));
      z.outer.push_back({cx + radius * std::cos(angle), cy + radius * std::sin(angle)});
    }
    bool apart = zoneDefect(z).empty();
    for (const Zone& o : zones) apart = apart && std::hypot(o.outer[0].x - cx, o.outer[0].y - cy) >= 300;
    if (apart) zones.push_back(std::move(z));
  }
  return zones;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> zoneCounts = {5, 10, 30}, cornerCounts = {8, 30, 60};
  std::size_t queries = 200, stops = 1000;
  double clearance = 10.0;
  bench::BenchOptions commandLine;
  commandLine.action("--zones", [&](const std::string& v) { zoneCounts = bench::parseList(v, &bench::parseInt); })
      .action("--corners", [&](const std::string& v) { cornerCounts = bench::parseList(v, &bench::parseInt); })
      .option("--queries", queries)
      .option("--stops", stops)
      .option("--clearance", clearance);
  if (const int code = commandLine.parse(argc, argv); code >= 0) return code;
  fmt::print("{:>6} {:>8} {:>11} {:>12} {:>14} {:>13} {:>9} {:>11} {:>9}\n", "zones", "corners", "candidates", "prepare (s)",
             "query (ms, med)", "worst (ms)", "detours", fmt::format("table {} (s)", stops), "peak MB");
  using Clock = std::chrono::steady_clock;
  for (int count : zoneCounts)
    for (int corners : cornerCounts) {
      std::mt19937_64 rng(1);
      const std::vector<Zone> zones = randomZones(count, corners, rng);
      const auto start = Clock::now();
      const ClearPaths oracle(zones, clearance);
      const double prepare = std::chrono::duration<double>(Clock::now() - start).count();
      std::uniform_real_distribution<double> u(0.0, 3000.0);
      std::vector<double> ms;
      std::size_t detours = 0;
      while (ms.size() < queries) {
        const Point a{u(rng), u(rng)}, b{u(rng), u(rng)};
        if (!oracle.clear(a) || !oracle.clear(b)) continue;
        const auto t = Clock::now();
        const ClearPath path = oracle.shortest(a, b);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t).count());
        detours += path.waypoints.size() > 2;
      }
      std::sort(ms.begin(), ms.end());
      std::vector<Point> points;
      while (points.size() < stops)
        if (const Point p{u(rng), u(rng)}; oracle.clear(p)) points.push_back(p);
      const auto tableStart = Clock::now();
      const std::vector<double> table = oracle.distanceTable(points);
      const double tableSeconds = std::chrono::duration<double>(Clock::now() - tableStart).count();
      fmt::print("{:>6} {:>8} {:>11} {:>12.3f} {:>14.3f} {:>13.3f} {:>8.0f}% {:>11.2f} {:>9.0f}\n", zones.size(), corners,
                 oracle.candidates().size(), prepare, ms[ms.size() / 2], ms.back(),
                 100.0 * static_cast<double>(detours) / static_cast<double>(ms.size()), tableSeconds, peakRssMb());
    }
  return 0;
}
