#pragma once
// Generator presets (docs/system-model.md, "Presets") and `--set key=value` overrides.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "system/Scenario.h"

namespace autowpt::generate {

/// The instance classes of Uchoa et al. (2017), "New benchmark instances for the Capacitated
/// Vehicle Routing Problem" (the X set): what the field benchmarks classical solvers on.
enum class DepotPlacement { Central, Eccentric, Random };
enum class CustomerPlacement { Random, Clustered, RandomClustered };
enum class DemandKind {
  Unitary,             ///< every demand 1
  SmallWide,           ///< U[1, 10]
  SmallNarrow,         ///< U[5, 10]
  LargeWide,           ///< U[1, 100]
  LargeNarrow,         ///< U[50, 100]
  Quadrant,            ///< U[51, 100] in the first and third quadrants around the grid's centre, U[1, 50] elsewhere
  ManySmallFewLarge,   ///< 70–95 % of the customers U[1, 10], the rest U[50, 100]
};
/// A class: each attribute unset is drawn from the scenario's seed (as the X set draws them).
struct CvrpClass {
  std::optional<DepotPlacement> depot;
  std::optional<CustomerPlacement> customers;
  std::optional<DemandKind> demand;
  /// r, the mean number of customers a route serves: the capacity is ⌈r·ΣD/N⌉ (at least the
  /// largest demand). Unset: triangular on [3, 25] with mode 6, as in the X set.
  std::optional<double> routeSize;
};

/// The most IoTDs a generated scenario has, everywhere (`generate --n`, `--set n=`, Python's
/// `generate(n=)`): the largest N whose scenario and plan files a round trip test reads back.
constexpr std::size_t kMaxGeneratedIotds = 1'000'000;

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
  /// cvrp-x: positions on the integer grid [0, 1000]², integer demands (MB) and the capacity of
  /// the class; the region, depot and data ranges above are not used.
  std::optional<CvrpClass> cvrp;
};

/// docs/system-model.md, "Presets" `paper`: 1 km square, depot in a corner, Table II of the paper.
GeneratorSettings paperPreset();
/// docs/system-model.md, "Presets" `field`: synthetic 3 km × 4 km field around Yuelu Mountain, DJI Matrice 100.
GeneratorSettings fieldPreset();
/// `cvrp-x`: CVRP instances of the X set's classes (Uchoa et al. 2017), N = 100 by default,
/// unlimited battery (`--set uav.battery_mah=…` gives one), rounded distances as CVRPLIB's.
GeneratorSettings cvrpXPreset();
/// A preset by name; throws InputError listing the known names.
GeneratorSettings presetByName(const std::string& name);
std::vector<std::string> presetNames();

/// Applies one "key=value" override (keys as in the scenario file: "uav.battery_mah",
/// "radio.noise_dbm", "area.width_m", "depot.x_m", plus "n", "data_mb_min", "data_mb_max";
/// for cvrp-x "cvrp.depot" = central|eccentric|random, "cvrp.customers" =
/// random|clustered|random-clustered, "cvrp.demand" = unitary|small-wide|small-narrow|
/// large-wide|large-narrow|quadrant|many-small, "cvrp.route_size" = r).
/// Throws InputError naming the key (and listing the known keys) or the value.
/// `source` names where the assignment came from in errors (a config file's overrides[k]).
/// cvrp-x refuses the keys its class settles (area, depot, data ranges, storage) by name.
void applyOverride(GeneratorSettings& settings, const std::string& assignment, const std::string& source = "--set");
/// Applies each override in order; a key given twice is refused (naming both), as a duplicate
/// key of a JSON file is, and so is "n" when `nGivenBy` names another option that set it.
void applyOverrides(GeneratorSettings& settings, const std::vector<std::string>& assignments,
                    const std::string& source = "--set", const std::string& nGivenBy = "");
std::vector<std::string> overrideKeys();

/// The names the cvrp-x keys take (and scenario names show).
std::string kindName(DepotPlacement kind);
std::string kindName(CustomerPlacement kind);
std::string kindName(DemandKind kind);

}  // namespace autowpt::generate
