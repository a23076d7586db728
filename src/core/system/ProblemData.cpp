#include "system/ProblemData.h"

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
}

}  // namespace autowpt
