#pragma once
// Generator presets (SPEC §2) and `--set key=value` overrides.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "system/Scenario.h"

namespace autowpt::generate {

/// Everything the generator needs; a preset is a filled-in value of this.
struct GeneratorSettings {
  std::string preset;               ///< "paper" or "field"
  std::size_t n = 500;              ///< number of IoTDs
  /// Region IoTDs are drawn from, in the local frame: [regionMin, regionMin + region].
  Point regionMin;
  Area region{1000.0, 1000.0};
  Point depot;                      ///< depot in the local frame
  /// Set for geodetic presets: the depot's WGS84 position; positions are written as lat/lon.
  std::optional<GeoPoint> depotGeo;
  UavSpec uav;
  RadioSpec radio;
  double dataMbMin = 0.2;           ///< D_i ~ uniform[dataMbMin, dataMbMax] MB
  double dataMbMax = 1.5;
  std::string nameSuffix;           ///< appended to the scenario name ("-synthetic")
};

/// SPEC §2 `paper`: 1 km square, depot in a corner, Table II of the paper.
GeneratorSettings paperPreset();
/// SPEC §2 `field`: synthetic 3 km × 4 km field around Yuelu Mountain, DJI Matrice 100.
GeneratorSettings fieldPreset();
/// A preset by name; throws InputError listing the known names.
GeneratorSettings presetByName(const std::string& name);
std::vector<std::string> presetNames();

/// Applies one "key=value" override (keys as in the scenario file: "uav.battery_mah",
/// "radio.noise_dbm", "area.width_m", "depot.x_m", plus "n", "data_mb_min", "data_mb_max").
/// Throws InputError naming the key (and listing the known keys) or the value.
/// `source` names where the assignment came from in errors (a config file's overrides[k]).
void applyOverride(GeneratorSettings& settings, const std::string& assignment, const std::string& source = "--set");
std::vector<std::string> overrideKeys();

}  // namespace autowpt::generate
