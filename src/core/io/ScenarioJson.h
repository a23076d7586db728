#pragma once
// The autowpt scenario JSON format (docs/file-formats.md), planar or geodetic.

#include <string>

#include "io/JsonFields.h"
#include "system/Scenario.h"

namespace autowpt::io {

/// Parses and validates a scenario document; `source` names it in errors (the file path).
Scenario readScenarioJson(const std::string& text, const std::string& source);

/// The scenario as a JSON document, one IoTD per line. Deterministic byte for byte.
std::string writeScenarioJson(const Scenario& scenario);

/// The `uav` and `radio` sections, shared with the GeoJSON reader.
UavSpec readUavSpec(const ObjectReader& uav);
RadioSpec readRadioSpec(const ObjectReader& radio);
OrderedJson uavSpecJson(const UavSpec& uav);
OrderedJson radioSpecJson(const RadioSpec& radio);

/// The `no_fly_zones` array at `path`: corners [x_m, y_m] in the local frame, or {"lat", "lon"}
/// objects projected to the frame at `depotGeo` for a geodetic scenario. Validation (a zone's
/// shape, stops within the clearance) is validateScenario's.
std::vector<NoFlyZone> readNoFlyZones(const Json& zones, const std::string& source, const std::string& path,
                                      const std::optional<GeoPoint>& depotGeo);
OrderedJson noFlyZonesJson(const std::vector<NoFlyZone>& zones);
/// A lat/lon pair read from `reader` with range checks.
GeoPoint readGeoPoint(const ObjectReader& reader, std::string_view latKey, std::string_view lonKey);

/// The file name without folders and extension, used where a document names no scenario.
std::string nameFromPath(const std::string& path);

}  // namespace autowpt::io
