#include "io/ScenarioLoader.h"

#include "io/Cvrplib.h"
#include "io/FileText.h"
#include "io/GeoJson.h"
#include "io/ScenarioJson.h"

namespace autowpt::io {

namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

Scenario parseScenario(const std::string& text, const std::string& source) {
  if (endsWith(source, ".vrp") || looksLikeCvrplib(text)) return readScenarioCvrplib(text, source);
  if (endsWith(source, ".geojson") || looksLikeGeoJson(text)) return readScenarioGeoJson(text, source);
  return readScenarioJson(text, source);
}

Scenario loadScenario(const std::string& path) { return parseScenario(readTextFile(path), path); }

}  // namespace autowpt::io
