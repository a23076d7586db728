#pragma once
// GeoJSON input (a FeatureCollection of Points) and GeoJSON plan output (one LineString per UAV).

#include <string>

#include "system/Plan.h"
#include "system/Scenario.h"

namespace autowpt::io {

/// Reads a FeatureCollection of Point features: each IoTD has a `data_mb` property and an
/// `id` (property or feature id); exactly one feature has `"depot": true`. Optional top-level
/// `name`, `uav` and `radio` members (as in the scenario JSON) override the `field` preset's
/// UAV and radio, which apply otherwise. Other members and properties are ignored, as GIS
/// tools add their own.
Scenario readScenarioGeoJson(const std::string& text, const std::string& source);

/// True if `document` text looks like GeoJSON (a FeatureCollection).
bool looksLikeGeoJson(const std::string& text);

/// The plan's routes as a FeatureCollection of LineStrings (depot → IoTDs → depot, [lon, lat]).
/// The scenario must be geodetic.
std::string writePlanGeoJson(const Scenario& scenario, const PlanReport& report);

}  // namespace autowpt::io
