// Malformed scenario and plan files: each must give exit code 2 and exactly one line on stderr
// that names the file and the field, and never crash. These also run under AddressSanitizer
// and UBSan (make test, build-asan).

#include <gtest/gtest.h>

#include <algorithm>

#include "cli/RunCli.h"

namespace autowpt::testing {
namespace {

const std::string kData = AUTOWPT_TEST_DATA;
const std::string kGoodScenario = kData + "/good/small.json";

struct BadInput {
  const char* file;   ///< under tests/data/bad
  const char* field;  ///< what the message must name besides the file
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.file; }

void expectOneLineError(const CliResult& r, const std::string& file, const std::string& field) {
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind(file + ": ", 0), 0u) << "does not start with the file: " << r.err.substr(0, 300);
  EXPECT_NE(r.err.find(field), std::string::npos) << "does not name " << field << ": " << r.err.substr(0, 300);
  EXPECT_LT(r.err.size(), 600u);
  EXPECT_EQ(r.out, "");
}

class BadScenario : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadScenario, IsRefusedWithOneLineNamingFileAndField) {
  const std::string file = kData + "/bad/" + GetParam().file;
  expectOneLineError(runCli({"energy", file}), file, GetParam().field);
  // The planner reads scenarios through the same path and refuses them the same way.
  const CliResult plan = runCli({"plan", file, "--solver", "nearest"});
  EXPECT_EQ(plan.exitCode, 2);
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadScenario,
    ::testing::Values(
        BadInput{"truncated.json", "not valid JSON: parse error at line 8"},
        BadInput{"empty.json", "not valid JSON"},
        BadInput{"top-level-array.json", "(top level)"},
        BadInput{"wrong-format.json", "format"},
        BadInput{"version-2.json", "version"},
        BadInput{"missing-uav.json", "uav: is missing"},
        BadInput{"missing-iotds.json", "iotds: is missing"},
        BadInput{"missing-noise.json", "radio.noise_dbm: is missing"},
        BadInput{"speed-as-string.json", "uav.speed_mps: must be a number"},
        BadInput{"nan-as-string.json", "iotds[1].data_mb: must be a number"},
        BadInput{"nan-literal.json", "line 11, column 57"},
        BadInput{"zero-speed.json", "uav.speed_mps: must be at least 0.1"},
        BadInput{"zero-storage.json", "uav.storage_mb: must be at least 1e-06"},
        BadInput{"negative-data.json", "iotds[0].data_mb: must not be negative"},
        BadInput{"huge-coordinate.json", "iotds[0].x_m"},
        BadInput{"overflowing-number.json", "1e400"},
        BadInput{"tiny-speed.json", "uav.speed_mps: must be at least 0.1 and at most 200 m/s"},
        BadInput{"extreme-altitude.json", "uav.altitude_m: must be at least 0.1 and at most 10000 m"},
        BadInput{"extreme-ref-gain.json", "radio.ref_gain_db: must be at least -200 and at most 30 dB"},
        BadInput{"extreme-wpt-power.json", "uav.wpt_power_w: must be at least 1e-06 and at most 1000000 W"},
        BadInput{"extreme-noise.json", "radio.noise_dbm: must be at least -250 and at most 50 dBm"},
        BadInput{"huge-data.json", "iotds[0].data_mb: must be at most 1000000 MB"},
        BadInput{"duplicate-key.json", "uav.speed_mps: appears twice"},
        BadInput{"unknown-field.json", "uav.colour: is not a known field"},
        BadInput{"duplicate-id.json", "iotds[1].id: duplicates"},
        BadInput{"id-as-number.json", "iotds[0].id: must be a string"},
        BadInput{"null-speed.json", "uav.speed_mps"},
        BadInput{"boolean-altitude.json", "uav.altitude_m"},
        BadInput{"unservable-battery.json", "iotds[0]: IoTD \"d1\" cannot be served even by a UAV of its own: it needs 5463.2 J"},
        BadInput{"unservable-storage.json", "iotds[2].data_mb: IoTD \"d3\" holds more data than a UAV can store (150 MB)"},
        BadInput{"eh-above-one.json", "radio.eh_efficiency"},
        BadInput{"outside-area.json", "iotds[2].x_m: lies outside the area"},
        BadInput{"iotds-not-array.json", "iotds: must be an array"},
        BadInput{"iotd-not-object.json", "iotds[1]: must be an object"},
        BadInput{"invalid-utf8.json", "ill-formed UTF-8"},
        BadInput{"control-char-id.json", "iotds[2].id: must not contain control characters"},
        BadInput{"geodetic-bad-latitude.json", "depot.lat"},
        BadInput{"geodetic-mixed-frames.json", "iotds[0].x_m"},
        BadInput{"cvrp-wrong-dimension.vrp", "DIMENSION"},
        BadInput{"cvrp-missing-demand-section.vrp", "DEMAND_SECTION: is missing"},
        BadInput{"cvrp-bad-coordinate.vrp", "NODE_COORD_SECTION line 9"},
        BadInput{"cvrp-depot-unterminated.vrp", "DEPOT_SECTION"},
        BadInput{"cvrp-two-depots.vrp", "DEPOT_SECTION"},
        BadInput{"cvrp-demand-over-capacity.vrp", "iotds[2].data_mb"},
        BadInput{"geojson-no-depot.geojson", "features"},
        BadInput{"geojson-bad-coordinates.geojson", "features[1].geometry.coordinates"},
        BadInput{"geojson-line-feature.geojson", "features[1].geometry.type"},
        BadInput{"geojson-polygon-not-no-fly.geojson", "features[2].properties.no_fly"},
        BadInput{"geojson-zone-over-depot.geojson", "depot: lies inside no-fly zone \"airfield\""},
        BadInput{"zone-iotd-inside.json", "iotds[0]: lies inside no-fly zone \"tower\" (value IoTD \"d1\")"},
        BadInput{"zone-depot-in-clearance.json", "depot: lies 4.24 m from no-fly zone \"hangar\", within its clearance of 10 m"},
        BadInput{"zone-bowtie.json", "no_fly_zones[0]: is not a no-fly zone: its polygon crosses or touches itself"},
        BadInput{"zone-walled-in.json", "iotds[0]: IoTD \"d1\" cannot be reached from the depot"},
        BadInput{"zone-corner-not-pair.json", "no_fly_zones[0].polygon[1]: must be a corner [x_m, y_m]"},
        BadInput{"zone-hole-outside.json", "its hole 1 is not strictly inside its polygon"},
        BadInput{"zone-negative-clearance.json", "clearance_m: must be at least 0"},
        BadInput{"geojson-depot-with-data.geojson", "features[0].properties.data_mb: is given on the depot"}));

class BadPlan : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadPlan, IsRefusedWithOneLineNamingFileAndField) {
  const std::string file = kData + "/bad/" + GetParam().file;
  expectOneLineError(runCli({"verify", kGoodScenario, file}), file, GetParam().field);
}

INSTANTIATE_TEST_SUITE_P(
    Files, BadPlan,
    ::testing::Values(BadInput{"plan-truncated.json", "not valid JSON"},
                      BadInput{"plan-missing-routes.json", "routes: is missing"},
                      BadInput{"plan-stops-mismatch.json", "routes[0].stops"},
                      BadInput{"plan-energy-as-string.json", "total_energy_j: must be a number"},
                      BadInput{"plan-negative-uav.json", "routes[0].uav"},
                      BadInput{"plan-wrong-format.json", "format"}));

// Plans that read but are another scenario's: wrong plans (exit 1, "rejected"), not bad input.
class WrongPlan : public ::testing::TestWithParam<BadInput> {};

TEST_P(WrongPlan, IsRejectedWithExitCode1AndTheReason) {
  const std::string file = kData + "/bad/" + GetParam().file;
  const CliResult r = runCli({"verify", kGoodScenario, file});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind(file + ": rejected: " + GetParam().field, 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");
}

INSTANTIATE_TEST_SUITE_P(
    Files, WrongPlan,
    ::testing::Values(BadInput{"plan-unknown-iotd.json", "routes[0].iotds[1]: names an IoTD the scenario does not have"},
                      BadInput{"plan-other-scenario.json", "scenario: names another scenario"},
                      BadInput{"plan-stop-id-mismatch.json", "routes[0].stops[1].id"}));

TEST(BadInput, AMillionCharacterIdGivesAShortMessage) {
  const ScratchDir dir;
  std::string text = slurp(kGoodScenario);
  text.replace(text.find("\"id\": \"d2\""), 10, "\"id\": \"" + std::string(1'000'000, 'x') + "\"");
  const std::string file = dir.file("long-id.json");
  std::ofstream(file) << text;
  expectOneLineError(runCli({"energy", file}), file, "iotds[1].id: is longer than 256 bytes");
}

TEST(BadInput, DeeplyNestedJsonDoesNotCrash) {
  const ScratchDir dir;
  std::string text = slurp(kGoodScenario);
  text.replace(text.find("\"speed_mps\": 10.0"), 17, "\"speed_mps\": " + std::string(100'000, '[') + std::string(100'000, ']'));
  const std::string file = dir.file("deep.json");
  std::ofstream(file) << text;
  expectOneLineError(runCli({"energy", file}), file, "uav.speed_mps: must be a number, not an array");
}

TEST(BadInput, AMissingFileIsReported) {
  const std::string file = kData + "/bad/no-such-file.json";
  expectOneLineError(runCli({"energy", file}), file, "cannot be opened");
}

TEST(BadInput, ADirectoryIsReported) {
  expectOneLineError(runCli({"energy", kData}), kData, "is a directory");
}

TEST(BadUsage, UnknownSolverListsTheKnownOnes) {
  const CliResult r = runCli({"plan", kGoodScenario, "--solver", "magic"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--solver: is not a known solver (known: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nearest, savings)"), std::string::npos) << r.err;
}

TEST(BadUsage, NoBatteryLimitCanBeSetAsInTheFileFormat) {
  const CliResult r = runCli({"generate", "--n", "5", "--set", "uav.battery_mah=null"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("\"battery_mah\": null"), std::string::npos) << r.out.substr(0, 400);
}

TEST(BadUsage, EachMistakeGivesExitCodeTwoAndOneLine) {
  const ScratchDir dir;
  const std::vector<std::vector<std::string>> mistakes = {
      {},
      {"fly"},
      {"plan"},
      {"plan", kGoodScenario, "--map", dir.file("map.jpg"), "-o", dir.file("p.json")},
      {"plan", kGoodScenario, "-o", dir.file("no/such/dir/p.json")},
      {"plan", kGoodScenario, "--geojson", dir.file("p.geojson")},
      {"generate", "--preset", "moon"},
      {"generate", "--n", "-5"},
      {"generate", "--n", "many"},
      {"generate", "--set", "uav.colour=red"},
      {"generate", "--set", "uav.speed_mps=fast"},
      {"generate", "--set", "uav.storage_mb=0"},
      {"verify", kGoodScenario},
      {"plan", kGoodScenario, "--improve", "nan"},
      {"plan", kGoodScenario, "--improve-iterations", "-1"},
      {"plan", kGoodScenario, "--solver", "savings", "--decode", "aug"},
      {"plan", kGoodScenario, "--solver", "nearest", "--model", "m.pt"},
      {"generate", "--set", "uav.speed_mps=null"},
  };
  for (const auto& args : mistakes) {
    const CliResult r = runCli(args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_EQ(r.exitCode, 2) << joined << "→ " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << joined << "→ " << r.err;
  }
}

}  // namespace
}  // namespace autowpt::testing
