#include "io/Cvrplib.h"

#include <fmt/format.h>

#include <charconv>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "generate/Presets.h"
#include "system/InputError.h"

namespace autowpt::io {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

class CvrplibParser {
 public:
  CvrplibParser(const std::string& text, const std::string& source) : source_(source) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines_.push_back(line);
  }

  Scenario parse() {
    std::size_t k = 0;
    // Header: "KEY : VALUE" lines until the first section.
    for (; k < lines_.size(); ++k) {
      const std::string line = trim(lines_[k]);
      if (line.empty()) continue;
      if (isSection(line)) break;
      const auto colon = line.find(':');
      if (colon == std::string::npos) fail(fmt::format("line {}", k + 1), line, "is neither a KEY : VALUE header nor a section name");
      header_[trim(line.substr(0, colon))] = {trim(line.substr(colon + 1)), k + 1};
    }
    for (; k < lines_.size();) {
      const std::string section = firstToken(trim(lines_[k]));
      ++k;
      if (section.empty()) continue;
      if (section == "EOF") break;
      if (section == "NODE_COORD_SECTION") k = readTable(k, section, 3, coords_);
      else if (section == "DEMAND_SECTION") k = readTable(k, section, 2, demands_);
      else if (section == "DEPOT_SECTION") k = readDepots(k);
      else fail(fmt::format("line {}", k), section, "is not a section autowpt reads (NODE_COORD_SECTION, DEMAND_SECTION, DEPOT_SECTION)");
    }
    return build();
  }

 private:
  struct HeaderValue {
    std::string text;
    std::size_t line;
  };

  static std::string firstToken(const std::string& line) {
    const auto t = tokens(line);
    return t.empty() ? "" : t.front();
  }
  static bool isSection(const std::string& line) {
    const std::string t = firstToken(line);
    return t.size() > 8 && t.substr(t.size() - 8) == "_SECTION" && line.find(':') == std::string::npos;
  }
  [[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& why) const {
    throw InputError(source_, field, value, why);
  }

  double number(const std::string& text, const std::string& field) const {
    double value = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value))
      fail(field, text, "must be a finite number");
    return value;
  }
  long long integer(const std::string& text, const std::string& field) const {
    long long value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (error != std::errc() || end != text.data() + text.size()) fail(field, text, "must be an integer");
    return value;
  }

  /// Rows "id v1 [v2]" until a line that is not a row; returns the index of that line.
  std::size_t readTable(std::size_t k, const std::string& section, std::size_t columns,
                        std::map<long long, std::vector<double>>& into) {
    if (!into.empty()) fail(section, "", "appears twice");
    seenSections_.push_back(section);
    for (; k < lines_.size(); ++k) {
      const auto t = tokens(lines_[k]);
      if (t.empty()) continue;
      if (isSection(trim(lines_[k])) || t.front() == "EOF") break;
      const std::string field = fmt::format("{} line {}", section, k + 1);
      if (t.size() != columns) fail(field, trim(lines_[k]), fmt::format("must have {} columns", columns));
      const long long id = integer(t[0], field);
      std::vector<double> values;
      for (std::size_t c = 1; c < columns; ++c) values.push_back(number(t[c], field));
      if (!into.emplace(id, std::move(values)).second) fail(field, t[0], "repeats a node number");
    }
    return k;
  }

  std::size_t readDepots(std::size_t k) {
    seenSections_.push_back("DEPOT_SECTION");
    for (; k < lines_.size(); ++k) {
      const auto t = tokens(lines_[k]);
      if (t.empty()) continue;
      const std::string field = fmt::format("DEPOT_SECTION line {}", k + 1);
      const long long id = integer(t[0], field);
      if (id == -1) return k + 1;
      depots_.push_back(id);
    }
    fail("DEPOT_SECTION", "", "is not terminated by -1");
  }

  const HeaderValue& requiredHeader(const std::string& key) const {
    auto it = header_.find(key);
    if (it == header_.end()) fail(key, "", "is missing");
    return it->second;
  }
  bool hasSection(const std::string& name) const {
    for (const auto& s : seenSections_)
      if (s == name) return true;
    return false;
  }

  Scenario build() const {
    if (auto type = header_.find("TYPE"); type != header_.end() && type->second.text != "CVRP")
      fail("TYPE", type->second.text, "must be CVRP");
    // Constraints the core has no counterpart for are refused by name, never planned as absent.
    if (auto it = header_.find("DISTANCE"); it != header_.end())
      fail("DISTANCE", it->second.text, "is not supported: autowpt has no route-length limit (its UAVs' limit is the battery)");
    if (auto it = header_.find("SERVICE_TIME"); it != header_.end())
      fail("SERVICE_TIME", it->second.text, "is not supported: autowpt's hover times follow from each IoTD's data");
    if (auto it = header_.find("VEHICLES"); it != header_.end())
      fail("VEHICLES", it->second.text, "is not supported: autowpt chooses the number of UAVs and has no fleet limit");
    const std::string weightType = requiredHeader("EDGE_WEIGHT_TYPE").text;
    if (weightType != "EUC_2D") fail("EDGE_WEIGHT_TYPE", weightType, "is not supported (autowpt reads EUC_2D)");
    const HeaderValue& dimensionText = requiredHeader("DIMENSION");
    const long long dimension = integer(dimensionText.text, "DIMENSION");
    if (dimension < 1 || dimension > 10'000'000) fail("DIMENSION", dimensionText.text, "must be between 1 and 10000000");
    const double capacity = number(requiredHeader("CAPACITY").text, "CAPACITY");
    if (!(capacity > 0.0)) fail("CAPACITY", requiredHeader("CAPACITY").text, "must be greater than 0");
    for (const char* section : {"NODE_COORD_SECTION", "DEMAND_SECTION", "DEPOT_SECTION"})
      if (!hasSection(section)) fail(section, "", "is missing");

    const auto count = static_cast<std::size_t>(dimension);
    if (coords_.size() != count)
      fail("DIMENSION", dimensionText.text, fmt::format("but NODE_COORD_SECTION lists {} nodes", coords_.size()));
    if (demands_.size() != count)
      fail("DIMENSION", dimensionText.text, fmt::format("but DEMAND_SECTION lists {} nodes", demands_.size()));
    for (const auto& [id, xy] : coords_) {
      if (id < 1 || id > dimension)
        fail("NODE_COORD_SECTION", std::to_string(id), fmt::format("node numbers must run from 1 to DIMENSION ({})", dimension));
      if (!demands_.count(id)) fail("DEMAND_SECTION", std::to_string(id), "has no demand for this node");
    }
    if (depots_.size() != 1)
      fail("DEPOT_SECTION", std::to_string(depots_.size()), "must name exactly one depot");
    const long long depotId = depots_.front();
    if (!coords_.count(depotId)) fail("DEPOT_SECTION", std::to_string(depotId), "is not a node of NODE_COORD_SECTION");
    if (demands_.at(depotId)[0] != 0.0)
      fail("DEMAND_SECTION", fmt::format("{}", demands_.at(depotId)[0]), "the depot's demand must be 0");

    const generate::GeneratorSettings paper = generate::paperPreset();
    Scenario s;
    if (auto name = header_.find("NAME"); name != header_.end()) s.name = name->second.text;
    s.uav = paper.uav;
    s.uav.batteryMah = std::numeric_limits<double>::infinity();
    s.uav.storageMb = capacity;
    s.radio = paper.radio;
    s.distanceRule = DistanceRule::RoundedEuclidean;
    const auto& depotXy = coords_.at(depotId);
    s.depot = {depotXy[0], depotXy[1]};
    for (const auto& [id, xy] : coords_) {
      if (id == depotId) continue;
      Iotd iotd;
      iotd.id = std::to_string(id);
      iotd.position = {xy[0], xy[1]};
      iotd.dataMb = demands_.at(id)[0];
      s.iotds.push_back(std::move(iotd));
    }
    return s;
  }

  const std::string& source_;
  std::vector<std::string> lines_;
  std::map<std::string, HeaderValue> header_;
  std::map<long long, std::vector<double>> coords_;
  std::map<long long, std::vector<double>> demands_;
  std::vector<long long> depots_;
  std::vector<std::string> seenSections_;
};

}  // namespace

bool looksLikeCvrplib(const std::string& text) {
  const auto start = text.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) return false;
  for (const char* key : {"NAME", "TYPE", "COMMENT", "DIMENSION"})
    if (text.compare(start, std::strlen(key), key) == 0) return true;
  return false;
}

Scenario readScenarioCvrplib(const std::string& text, const std::string& source) {
  Scenario s = CvrplibParser(text, source).parse();
  if (s.name.empty()) s.name = source;
  validateScenario(s, source);
  return s;
}

}  // namespace autowpt::io
