#pragma once
// Small scenarios built by hand for tests, with round numbers so expected figures can be
// computed in the test itself.

#include <string>
#include <vector>

#include "system/Scenario.h"

namespace autowpt::testing {

/// The paper preset's UAV and radio (docs/system-model.md, "Presets") over a 1 km square with the depot at (0, 0).
inline Scenario paperScenario(std::vector<Iotd> iotds, std::string name = "hand") {
  Scenario s;
  s.name = std::move(name);
  s.area = Area{1000.0, 1000.0};
  s.depot = {0.0, 0.0};
  s.iotds = std::move(iotds);
  return s;
}

inline Iotd iotd(std::string id, double x, double y, double dataMb) {
  Iotd i;
  i.id = std::move(id);
  i.position = {x, y};
  i.dataMb = dataMb;
  return i;
}

}  // namespace autowpt::testing
