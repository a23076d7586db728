#include "generate/Presets.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <functional>
#include <map>

#include "system/InputError.h"

namespace autowpt::generate {

GeneratorSettings paperPreset() {
  GeneratorSettings s;
  s.preset = "paper";
  s.n = 500;
  s.regionMin = {0.0, 0.0};
  s.region = {1000.0, 1000.0};
  s.depot = {0.0, 0.0};
  s.uav = UavSpec{};     // Table II values are the UavSpec defaults
  s.radio = RadioSpec{};
  s.dataMbMin = 0.2;
  s.dataMbMax = 1.5;
  return s;
}

GeneratorSettings fieldPreset() {
  GeneratorSettings s;
  s.preset = "field";
  s.n = 125;
  // The paper gives no coordinates. The data center sits near the radio tower on Yuelu
  // Mountain, Changsha; IoTDs spread over about 3 km (east) × 4 km (north) around it.
  s.depotGeo = GeoPoint{28.1850, 112.9360};
  s.depot = {0.0, 0.0};
  s.regionMin = {-1500.0, -2600.0};
  s.region = {3000.0, 4000.0};
  // DJI Matrice 100 with a TB48D battery (Table V): 5700 mAh at 22.8 V.
  s.uav.speedMps = 10.0;
  s.uav.altitudeM = 20.0;
  s.uav.batteryMah = 5700.0;
  s.uav.batteryVoltageV = 22.8;
  s.uav.flightPowerW = 250.0;
  // Hover power = battery energy / 40 minutes of hover time.
  s.uav.hoverPowerW = units::batteryJoules(5700.0, 22.8) / (40.0 * 60.0);
  s.uav.wptPowerW = 0.5;
  s.uav.collectPowerW = 0.5;
  s.uav.storageMb = 500.0;
  s.dataMbMin = 10.0;
  s.dataMbMax = 40.0;
  s.nameSuffix = "-synthetic";
  return s;
}

GeneratorSettings cvrpXPreset() {
  GeneratorSettings s = paperPreset();  // the paper's UAV and radio, as CVRPLIB files read
  s.preset = "cvrp-x";
  s.n = 100;
  s.region = {1000.0, 1000.0};
  s.uav.batteryMah = std::numeric_limits<double>::infinity();
  s.cvrp = CvrpClass{};
  return s;
}

namespace {

/// Every preset by the name --preset, configs and files use, in the order --help lists them.
const std::vector<std::pair<std::string, GeneratorSettings (*)()>>& presetRegistry() {
  static const std::vector<std::pair<std::string, GeneratorSettings (*)()>> registry = {
      {"paper", &paperPreset}, {"field", &fieldPreset}, {"cvrp-x", &cvrpXPreset}};
  return registry;
}

}  // namespace

std::vector<std::string> presetNames() {
  std::vector<std::string> names;
  for (const auto& [name, make] : presetRegistry()) names.push_back(name);
  return names;
}

GeneratorSettings presetByName(const std::string& name) {
  for (const auto& [known, make] : presetRegistry())
    if (known == name) return make();
  throw InputError("--preset", "", name, fmt::format("is not a known preset (known: {})", fmt::join(presetNames(), ", ")));
}

namespace {

using Setter = std::function<void(GeneratorSettings&, double)>;

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = {
      {"n", [](GeneratorSettings& s, double v) { s.n = static_cast<std::size_t>(v); }},
      {"data_mb_min", [](GeneratorSettings& s, double v) { s.dataMbMin = v; }},
      {"data_mb_max", [](GeneratorSettings& s, double v) { s.dataMbMax = v; }},
      {"area.width_m", [](GeneratorSettings& s, double v) { s.region.widthM = v; }},
      {"area.height_m", [](GeneratorSettings& s, double v) { s.region.heightM = v; }},
      {"depot.x_m", [](GeneratorSettings& s, double v) { s.depot.x = v; }},
      {"depot.y_m", [](GeneratorSettings& s, double v) { s.depot.y = v; }},
      {"uav.speed_mps", [](GeneratorSettings& s, double v) { s.uav.speedMps = v; }},
      {"uav.altitude_m", [](GeneratorSettings& s, double v) { s.uav.altitudeM = v; }},
      {"uav.flight_power_w", [](GeneratorSettings& s, double v) { s.uav.flightPowerW = v; }},
      {"uav.hover_power_w", [](GeneratorSettings& s, double v) { s.uav.hoverPowerW = v; }},
      {"uav.wpt_power_w", [](GeneratorSettings& s, double v) { s.uav.wptPowerW = v; }},
      {"uav.collect_power_w", [](GeneratorSettings& s, double v) { s.uav.collectPowerW = v; }},
      {"uav.battery_mah", [](GeneratorSettings& s, double v) { s.uav.batteryMah = v; }},
      {"uav.battery_voltage_v", [](GeneratorSettings& s, double v) { s.uav.batteryVoltageV = v; }},
      {"uav.storage_mb", [](GeneratorSettings& s, double v) { s.uav.storageMb = v; }},
      {"radio.bandwidth_hz", [](GeneratorSettings& s, double v) { s.radio.bandwidthHz = v; }},
      {"radio.noise_dbm", [](GeneratorSettings& s, double v) { s.radio.noiseDbm = v; }},
      {"radio.ref_gain_db", [](GeneratorSettings& s, double v) { s.radio.refGainDb = v; }},
      {"radio.eh_efficiency", [](GeneratorSettings& s, double v) { s.radio.ehEfficiency = v; }},
  };
  return table;
}

/// The cvrp-x class keys, whose values are names (route_size a number).
template <typename Kind>
const std::vector<std::pair<std::string, Kind>>& kindNames();
template <>
const std::vector<std::pair<std::string, DepotPlacement>>& kindNames() {
  static const std::vector<std::pair<std::string, DepotPlacement>> names = {
      {"central", DepotPlacement::Central}, {"eccentric", DepotPlacement::Eccentric}, {"random", DepotPlacement::Random}};
  return names;
}
template <>
const std::vector<std::pair<std::string, CustomerPlacement>>& kindNames() {
  static const std::vector<std::pair<std::string, CustomerPlacement>> names = {
      {"random", CustomerPlacement::Random}, {"clustered", CustomerPlacement::Clustered}, {"random-clustered", CustomerPlacement::RandomClustered}};
  return names;
}
template <>
const std::vector<std::pair<std::string, DemandKind>>& kindNames() {
  static const std::vector<std::pair<std::string, DemandKind>> names = {
      {"unitary", DemandKind::Unitary},         {"small-wide", DemandKind::SmallWide}, {"small-narrow", DemandKind::SmallNarrow},
      {"large-wide", DemandKind::LargeWide},    {"large-narrow", DemandKind::LargeNarrow}, {"quadrant", DemandKind::Quadrant},
      {"many-small", DemandKind::ManySmallFewLarge}};
  return names;
}

template <typename Kind>
Kind kindByName(const std::string& source, const std::string& key, const std::string& text) {
  std::vector<std::string> known;
  for (const auto& [name, kind] : kindNames<Kind>()) {
    if (name == text) return kind;
    known.push_back(name);
  }
  throw InputError(source, key, text, fmt::format("is not a known kind (known: {})", fmt::join(known, ", ")));
}

const std::vector<std::string> kCvrpKeys = {"cvrp.customers", "cvrp.demand", "cvrp.depot", "cvrp.route_size"};
/// What the cvrp-x class settles itself (generateCvrpX never reads these settings).
const std::vector<std::string> kCvrpSettledKeys = {"area.width_m", "area.height_m", "depot.x_m", "depot.y_m",
                                                   "data_mb_min", "data_mb_max", "uav.storage_mb"};

/// Applies a cvrp-x class key; false for any other key.
bool applyCvrpOverride(GeneratorSettings& settings, const std::string& key, const std::string& text, const std::string& source) {
  if (std::find(kCvrpKeys.begin(), kCvrpKeys.end(), key) == kCvrpKeys.end()) return false;
  if (!settings.cvrp) throw InputError(source, key, text, "is a key of the cvrp-x preset");
  CvrpClass& c = *settings.cvrp;
  if (key == "cvrp.depot") c.depot = kindByName<DepotPlacement>(source, key, text);
  if (key == "cvrp.customers") c.customers = kindByName<CustomerPlacement>(source, key, text);
  if (key == "cvrp.demand") c.demand = kindByName<DemandKind>(source, key, text);
  if (key == "cvrp.route_size") {
    double r = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), r);
    if (error != std::errc() || end != text.data() + text.size() || !(r >= 1.0 && r <= 1e6))
      throw InputError(source, key, text, "must be a number of customers per route from 1 to 1000000");
    c.routeSize = r;
  }
  return true;
}

}  // namespace

std::string kindName(DepotPlacement kind) {
  for (const auto& [name, k] : kindNames<DepotPlacement>()) if (k == kind) return name;
  return "";
}
std::string kindName(CustomerPlacement kind) {
  for (const auto& [name, k] : kindNames<CustomerPlacement>()) if (k == kind) return name;
  return "";
}
std::string kindName(DemandKind kind) {
  for (const auto& [name, k] : kindNames<DemandKind>()) if (k == kind) return name;
  return "";
}

std::vector<std::string> overrideKeys() {
  std::vector<std::string> keys;
  for (const auto& [key, setter] : setters()) keys.push_back(key);
  keys.insert(keys.end(), kCvrpKeys.begin(), kCvrpKeys.end());
  std::sort(keys.begin(), keys.end());
  return keys;
}

void applyOverride(GeneratorSettings& settings, const std::string& assignment, const std::string& source) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos)
    throw InputError(source, "", assignment, "must have the form key=value");
  const std::string key = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  if (applyCvrpOverride(settings, key, text, source)) return;
  auto it = setters().find(key);
  if (it == setters().end())
    throw InputError(source, key, "", "is not a known key (known: " + fmt::format("{}", fmt::join(overrideKeys(), ", ")) + ")");
  if (settings.cvrp && std::find(kCvrpSettledKeys.begin(), kCvrpSettledKeys.end(), key) != kCvrpSettledKeys.end())
    throw InputError(source, key, text,
                     "is settled by the cvrp-x class (the grid [0, 1000]², its depot, integer demands and the capacity ⌈r·ΣD/N⌉): "
                     "use cvrp.depot, cvrp.demand or cvrp.route_size");
  double value = 0.0;
  if (key == "uav.battery_mah" && text == "null") {  // as in the scenario file: no battery limit
    it->second(settings, std::numeric_limits<double>::infinity());
    return;
  }
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value))
    throw InputError(source, key, text, "must be a finite number");
  if (key == "n" && (value < 0.0 || value > static_cast<double>(kMaxGeneratedIotds) || value != std::floor(value)))
    throw InputError(source, key, text, fmt::format("must be a whole number from 0 to {}", kMaxGeneratedIotds));
  it->second(settings, value);
}

void applyOverrides(GeneratorSettings& settings, const std::vector<std::string>& assignments, const std::string& source,
                    const std::string& nGivenBy) {
  std::map<std::string, std::size_t> seen;
  for (std::size_t k = 0; k < assignments.size(); ++k) {
    const std::string key = assignments[k].substr(0, assignments[k].find('='));
    if (key == "n" && !nGivenBy.empty())
      throw InputError(source, key, assignments[k], fmt::format("sets the number of IoTDs that {} sets already: give one", nGivenBy));
    const auto [previous, fresh] = seen.emplace(key, k);
    if (!fresh)
      throw InputError(source, key, assignments[k], fmt::format("is given twice (also \"{}\"): give each key once", assignments[previous->second]));
    applyOverride(settings, assignments[k], source);
  }
}

}  // namespace autowpt::generate
