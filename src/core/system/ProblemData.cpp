#include "system/ProblemData.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "geometry/ClearPaths.h"
#include "geometry/FlightDistances.h"

namespace autowpt {

ProblemData::ProblemData(const Scenario& scenario)
    : scenario_(&scenario),
      energy_(scenario.uav, scenario.radio),
      batteryJ_(scenario.uav.batteryJoules()),
      storageBits_(scenario.uav.storageBits()) {
  const std::size_t n = scenario.iotds.size();
  positions_.reserve(n);
  dataBits_.reserve(n);
  service_.reserve(n);
  depotDistance_.reserve(n);
  for (const Iotd& iotd : scenario.iotds) {
    positions_.push_back(iotd.position);
    dataBits_.push_back(iotd.dataBits());
    service_.push_back(energy_.service(iotd.dataBits()));
    depotDistance_.push_back(scenario.distance(scenario.depot, iotd.position));
  }
  if (scenario.hasNoFlyZones()) {
    // Legs round the zones, found as planners ask (the depot's at once, in one search).
    clearPaths_ = geometry::clearPathsOf(scenario);
    std::vector<Point> stops{scenario.depot};
    stops.insert(stops.end(), positions_.begin(), positions_.end());
    flights_ = std::make_shared<const geometry::FlightDistances>(clearPaths_, std::move(stops));
    for (std::size_t i = 0; i < n; ++i) depotDistance_[i] = flights_->fromFirst()[i + 1];
  }
  checkWhatPlannersNeed();
}

double ProblemData::flownDistance(std::size_t a, std::size_t b) const { return flights_->distance(a, b); }

std::vector<Point> ProblemData::detour(std::size_t from, std::size_t to) const {
  if (!clearPaths_) return {};
  return clearPaths_->detour(from == kDepot ? depot() : positions_[from], to == kDepot ? depot() : positions_[to]);
}

void ProblemData::checkWhatPlannersNeed() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("ProblemData: " + what + " (the scenario did not pass validateScenario)");
  };
  const UavSpec& uav = scenario_->uav;
  if (!(uav.speedMps > 0.0 && std::isfinite(uav.speedMps))) fail("the speed is not a finite positive number");
  if (!(storageBits_ > 0.0 && std::isfinite(storageBits_))) fail("the storage is not a finite positive number");
  if (!(batteryJ_ > 0.0)) fail("the battery is not positive");
  if (!std::isfinite(scenario_->depot.x) || !std::isfinite(scenario_->depot.y)) fail("the depot is not a finite position");
  for (std::size_t i = 0; i < positions_.size(); ++i)
    if (!std::isfinite(positions_[i].x) || !std::isfinite(positions_[i].y) || !(dataBits_[i] >= 0.0 && std::isfinite(dataBits_[i])) ||
        !(service_[i].energyJ >= 0.0 && std::isfinite(service_[i].energyJ)))
      fail("IoTD " + std::to_string(i) + " has a position, data size or hover energy that is not finite and non-negative");
  // Every stop the depot reaches, every other stop reaches too (through the depot).
  for (double d : depotDistance_)
    if (!std::isfinite(d)) fail("a stop has no clear path from the depot");
}

}  // namespace autowpt
