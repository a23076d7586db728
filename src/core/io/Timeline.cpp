#include "io/Timeline.h"

#include <fmt/format.h>

#include <cmath>

#include "system/Units.h"

namespace autowpt::io {

std::string writeTimelineCsv(const ProblemData& problem, const PlanReport& report) {
  const Scenario& scenario = problem.scenario();
  const double speed = scenario.uav.speedMps, battery = problem.batteryJ(), storage = problem.storageBits();
  const bool limited = std::isfinite(battery);
  auto batteryColumns = [&](double left) {
    return limited ? fmt::format("{:.3f},{:.3f}", left, 100.0 * left / battery) : std::string(",");
  };
  std::string out = "uav,stop,iotd,arrival_s,wpt_s,collect_s,departure_s,battery_left_j,battery_left_pct,storage_left_mb\n";
  for (const RouteReport& route : report.routes) {
    double t = 0.0, batteryLeft = battery, storageLeft = storage;
    Point here = problem.depot();
    auto fly = [&](Point to) {
      const double metres = scenario.distance(here, to);
      t += metres / speed;
      batteryLeft -= problem.flightJoulesPerMetre() * metres;
      here = to;
    };
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      const StopReport& stop = route.stops[k];
      fly(problem.position(stop.iotd));
      const double arrival = t;
      t += stop.wptSeconds + stop.collectSeconds;
      batteryLeft -= stop.energyJ;
      storageLeft -= problem.dataBits(stop.iotd);
      out += fmt::format("{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{},{:.6f}\n", route.uav, k + 1, scenario.iotds[stop.iotd].id, arrival,
                         stop.wptSeconds, stop.collectSeconds, t, batteryColumns(batteryLeft), units::bitsToMb(storageLeft));
    }
    fly(problem.depot());
    out += fmt::format("{},return,depot,{:.3f},0,0,{:.3f},{},{:.6f}\n", route.uav, t, t, batteryColumns(batteryLeft),
                       units::bitsToMb(storageLeft));
  }
  return out;
}

}  // namespace autowpt::io
