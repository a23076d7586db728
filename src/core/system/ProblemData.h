#pragma once
// The immutable, precomputed view of a validated scenario that planners and the verifier share:
// positions, per-IoTD data, hover times and energy (problem P1 solved once), UAV limits.
// IoTDs are addressed by their index in Scenario::iotds; the depot has no index.

#include <memory>
#include <vector>

#include "system/EnergyModel.h"
#include "system/Scenario.h"

namespace autowpt {

namespace geometry {
class ClearPaths;
class FlightDistances;
}

class ProblemData {
 public:
  /// `scenario` must have passed validateScenario (its errors are the user's, with the field
  /// named); it must outlive this object. What every planner and the verifier divide by or
  /// compare against is checked here too (a finite positive speed, storage and battery, finite
  /// positions, finite non-negative data and hover energies): std::invalid_argument, an internal
  /// error, when a caller skipped the validation.
  explicit ProblemData(const Scenario& scenario);
  /// A temporary scenario would not outlive it (the object keeps a pointer to it).
  explicit ProblemData(Scenario&&) = delete;

  const Scenario& scenario() const { return *scenario_; }
  const EnergyModel& energyModel() const { return energy_; }
  std::size_t size() const { return positions_.size(); }

  Point depot() const { return scenario_->depot; }
  Point position(std::size_t iotd) const { return positions_[iotd]; }
  double dataBits(std::size_t iotd) const { return dataBits_[iotd]; }
  /// e_i, J.
  double hoverEnergy(std::size_t iotd) const { return service_[iotd].energyJ; }
  const ServiceTimes& service(std::size_t iotd) const { return service_[iotd]; }

  /// The flown distance between two IoTDs: straight under the distance rule, or with no-fly
  /// zones the shortest path round them (flights()).
  double distance(std::size_t from, std::size_t to) const {
    if (flights_) return flownDistance(from + 1, to + 1);
    return scenario_->distance(positions_[from], positions_[to]);
  }
  double distanceToDepot(std::size_t iotd) const { return depotDistance_[iotd]; }
  /// With no-fly zones, every flown distance, found as asked: stop 0 the depot and IoTD i stop
  /// i + 1 (the local search's node order); null without zones. Shared with those that outlive
  /// this object (a decoder's row constants).
  const geometry::FlightDistances* flights() const { return flights_.get(); }
  std::shared_ptr<const geometry::FlightDistances> sharedFlights() const { return flights_; }
  /// The no-fly zones' oracle (null without zones): the path a detouring leg flies.
  const geometry::ClearPaths* clearPaths() const { return clearPaths_.get(); }
  /// The waypoints a leg flies strictly between its ends (empty when straight); `kDepot` for
  /// the depot's end.
  static constexpr std::size_t kDepot = static_cast<std::size_t>(-1);
  std::vector<Point> detour(std::size_t from, std::size_t to) const;

  double batteryJ() const { return batteryJ_; }        ///< E_max (may be +inf)
  double storageBits() const { return storageBits_; }  ///< C_max
  double flightJoulesPerMetre() const { return energy_.flightJoulesPerMetre(); }

 private:
  void checkWhatPlannersNeed() const;
  double flownDistance(std::size_t a, std::size_t b) const;  // flights_->distance, out of line
  const Scenario* scenario_;
  EnergyModel energy_;
  std::vector<Point> positions_;
  std::vector<double> dataBits_;
  std::vector<ServiceTimes> service_;
  std::vector<double> depotDistance_;
  std::shared_ptr<const geometry::ClearPaths> clearPaths_;
  std::shared_ptr<const geometry::FlightDistances> flights_;
  double batteryJ_;
  double storageBits_;
};

}  // namespace autowpt
