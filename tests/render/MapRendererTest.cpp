#include "render/MapRenderer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "generate/Generator.h"
#include "heuristics/NearestNeighbour.h"
#include "io/FileText.h"
#include "system/InputError.h"

namespace autowpt {
namespace {

class MapRenderer : public ::testing::Test {
 protected:
  void SetUp() override {
    auto settings = generate::paperPreset();
    settings.n = 80;
    scenario_ = generate::generateScenario(settings, 2);
    const ProblemData problem(scenario_);
    report_ = evaluatePlan(problem, heuristics::solveNearestNeighbour(problem));
    dir_ = std::filesystem::temp_directory_path() / ("autowpt-map-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  Scenario scenario_;
  PlanReport report_;
  std::filesystem::path dir_;
};

TEST_F(MapRenderer, WritesAPngImage) {
  const std::string path = (dir_ / "m.png").string();
  render::renderMap(scenario_, report_, path);
  const std::string bytes = io::readTextFile(path);
  ASSERT_GT(bytes.size(), 10000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  // IHDR width and height, big-endian at bytes 16..23: 1280 × 900.
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
  };
  EXPECT_EQ(be32(16), 1280);
  EXPECT_EQ(be32(20), 900);
}

TEST_F(MapRenderer, WritesAnSvgDocument) {
  const std::string path = (dir_ / "m.svg").string();
  render::renderMap(scenario_, report_, path);
  const std::string svg = io::readTextFile(path);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_GT(svg.size(), 10000u);
}

TEST_F(MapRenderer, RefusesOtherFormats) {
  EXPECT_THROW(render::renderMap(scenario_, report_, (dir_ / "m.jpg").string()), InputError);
}

}  // namespace
}  // namespace autowpt
