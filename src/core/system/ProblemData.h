#pragma once
// The immutable, precomputed view of a validated scenario that planners and the verifier share:
// positions, per-IoTD data, hover times and energy (problem P1 solved once), UAV limits.
// IoTDs are addressed by their index in Scenario::iotds; the depot has no index.

#include <vector>

#include "system/EnergyModel.h"
#include "system/Scenario.h"

namespace autowpt {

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

  double distance(std::size_t from, std::size_t to) const {
    return scenario_->distance(positions_[from], positions_[to]);
  }
  double distanceToDepot(std::size_t iotd) const { return depotDistance_[iotd]; }

  double batteryJ() const { return batteryJ_; }        ///< E_max (may be +inf)
  double storageBits() const { return storageBits_; }  ///< C_max
  double flightJoulesPerMetre() const { return energy_.flightJoulesPerMetre(); }

 private:
  void checkWhatPlannersNeed() const;
  const Scenario* scenario_;
  EnergyModel energy_;
  std::vector<Point> positions_;
  std::vector<double> dataBits_;
  std::vector<ServiceTimes> service_;
  std::vector<double> depotDistance_;
  double batteryJ_;
  double storageBits_;
};

}  // namespace autowpt
