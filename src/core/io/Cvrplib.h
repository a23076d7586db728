#pragma once
// CVRPLIB `.vrp` input (TSPLIB-style CVRP, EDGE_WEIGHT_TYPE EUC_2D).
//
// Mapping: each customer becomes an IoTD with id = its node number and data_mb = its demand;
// CAPACITY becomes storage_mb; the battery is unlimited (CVRP has no route-energy limit);
// distances are rounded to the nearest integer as CVRPLIB defines EUC_2D costs. The other UAV
// and radio parameters are the `paper` preset's, so plans still carry energy figures.

#include <string>

#include "system/Scenario.h"

namespace autowpt::io {

Scenario readScenarioCvrplib(const std::string& text, const std::string& source);

/// True if the text starts like a TSPLIB/CVRPLIB file (a NAME or similar header line).
bool looksLikeCvrplib(const std::string& text);

}  // namespace autowpt::io
