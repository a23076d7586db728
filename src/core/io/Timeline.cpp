#include "io/Timeline.h"

#include <fmt/format.h>

#include <cmath>

#include "io/Csv.h"
#include "system/Units.h"

namespace autowpt::io {

std::vector<RouteTimeline> routeTimelines(const ProblemData& problem, const PlanReport& report) {
  const Scenario& scenario = problem.scenario();
  std::vector<RouteTimeline> timelines;
  timelines.reserve(report.routes.size());
  for (const RouteReport& route : report.routes) {
    RouteTimeline timeline{route.uav, {}, 0.0, 0.0, problem.batteryJ(), problem.storageBits()};
    double t = 0.0;
    Point here = problem.depot();
    // A leg: straight, or round no-fly zones through the waypoints the plan states.
    auto fly = [&](std::size_t leg, Point to) {
      double metres = 0.0;
      if (!scenario.hasNoFlyZones()) {
        metres = scenario.distance(here, to);
      } else {
        for (const Point& p : route.viaOf(leg)) metres += std::hypot(p.x - here.x, p.y - here.y), here = p;
        metres += std::hypot(to.x - here.x, to.y - here.y);
      }
      t += metres / scenario.uav.speedMps;
      timeline.energyUsedJ += problem.flightJoulesPerMetre() * metres;
      timeline.batteryLeftJ = problem.batteryJ() - timeline.energyUsedJ;
      here = to;
    };
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      const StopReport& stop = route.stops[k];
      fly(k, problem.position(stop.iotd));
      const double arrival = t;
      t += stop.wptSeconds + stop.collectSeconds;
      timeline.energyUsedJ += stop.energyJ;
      timeline.batteryLeftJ = problem.batteryJ() - timeline.energyUsedJ;
      timeline.storageLeftBits -= problem.dataBits(stop.iotd);
      timeline.stops.push_back({stop.iotd, arrival, t, timeline.energyUsedJ, timeline.batteryLeftJ, timeline.storageLeftBits});
    }
    fly(route.stops.size(), problem.depot());
    timeline.returnS = t;
    timelines.push_back(std::move(timeline));
  }
  return timelines;
}

std::string writeTimelineCsv(const ProblemData& problem, const PlanReport& report) {
  const Scenario& scenario = problem.scenario();
  const double battery = problem.batteryJ();
  auto batteryColumns = [&](double left) {
    return std::isfinite(battery) ? fmt::format("{:.3f},{:.3f}", left, 100.0 * left / battery) : std::string(",");
  };
  std::string out = "uav,stop,iotd,arrival_s,wpt_s,collect_s,departure_s,battery_left_j,battery_left_pct,storage_left_mb\n";
  const std::vector<RouteTimeline> timelines = routeTimelines(problem, report);
  for (std::size_t r = 0; r < timelines.size(); ++r) {
    const RouteTimeline& timeline = timelines[r];
    for (std::size_t k = 0; k < timeline.stops.size(); ++k) {
      const TimelineStop& stop = timeline.stops[k];
      const StopReport& times = report.routes[r].stops[k];
      out += fmt::format("{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{},{:.6f}\n", timeline.uav, k + 1, csvField(scenario.iotds[stop.iotd].id),
                         stop.arrivalS, times.wptSeconds, times.collectSeconds, stop.departureS, batteryColumns(stop.batteryLeftJ),
                         units::bitsToMb(stop.storageLeftBits));
    }
    out += fmt::format("{},return,depot,{:.3f},0,0,{:.3f},{},{:.6f}\n", timeline.uav, timeline.returnS, timeline.returnS,
                       batteryColumns(timeline.batteryLeftJ), units::bitsToMb(timeline.storageLeftBits));
  }
  return out;
}

}  // namespace autowpt::io
