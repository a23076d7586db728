#include "render/MapRenderer.h"

#include <gtest/gtest.h>

#include <cairo.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>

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
  // IHDR width and height, big-endian at bytes 16..23: 1710 × 900 (map, legend, battery chart).
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
  };
  EXPECT_EQ(be32(16), 1710);
  EXPECT_EQ(be32(20), 900);
}

/// Pixels of a PNG (ARGB32) and whether one is close to a colour drawn at 90 % over white.
struct Pixels {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface{nullptr, &cairo_surface_destroy};
  bool near(int x, int y, double r, double g, double b) const {
    const unsigned char* row = cairo_image_surface_get_data(surface.get()) + y * cairo_image_surface_get_stride(surface.get());
    const std::uint32_t argb = reinterpret_cast<const std::uint32_t*>(row)[x];
    auto channel = [](std::uint32_t v, int shift) { return ((v >> shift) & 0xff) / 255.0; };
    auto over = [](double c) { return 0.9 * c + 0.1; };
    return std::abs(channel(argb, 16) - over(r)) < 0.06 && std::abs(channel(argb, 8) - over(g)) < 0.06 &&
           std::abs(channel(argb, 0) - over(b)) < 0.06;
  }
};

TEST_F(MapRenderer, DrawsEachRoutesBatteryBesideTheMap) {
  auto settings = generate::paperPreset();
  settings.n = 200;
  const Scenario s = generate::generateScenario(settings, 3);
  const ProblemData problem(s);
  const PlanReport report = evaluatePlan(problem, heuristics::solveNearestNeighbour(problem));
  ASSERT_GE(report.routes.size(), 2u);
  const std::string path = (dir_ / "b.png").string();
  render::renderMap(s, report, path);
  Pixels png;
  png.surface.reset(cairo_image_surface_create_from_png(path.c_str()));
  ASSERT_EQ(cairo_surface_status(png.surface.get()), CAIRO_STATUS_SUCCESS);
  // Right of the legend (x ≥ 1230) only the chart draws; it holds the first two routes' colours.
  bool first = false, second = false;
  for (int y = 60; y < 560; ++y)
    for (int x = 1230; x < cairo_image_surface_get_width(png.surface.get()); ++x) {
      first = first || png.near(x, y, 0.122, 0.467, 0.706);
      second = second || png.near(x, y, 1.000, 0.498, 0.055);
    }
  EXPECT_TRUE(first);
  EXPECT_TRUE(second);
}

TEST_F(MapRenderer, ALongNameWithANewlineIsCutToTheImage) {
  scenario_.name = "survey\nof " + std::string(600, 'W');
  const std::string path = (dir_ / "long.png").string();
  render::renderMap(scenario_, report_, path);
  Pixels png;
  png.surface.reset(cairo_image_surface_create_from_png(path.c_str()));
  ASSERT_EQ(cairo_surface_status(png.surface.get()), CAIRO_STATUS_SUCCESS);
  cairo_surface_flush(png.surface.get());
  const int width = cairo_image_surface_get_width(png.surface.get());
  // The title's band near the right edge stays white: the name ends in "…" before it.
  int ink = 0, title = 0;
  for (int y = 10; y < 38; ++y) {
    for (int x = width - 14; x < width; ++x) ink += !png.near(x, y, 1.0, 1.0, 1.0);
    for (int x = 100; x < 400; ++x) title += !png.near(x, y, 1.0, 1.0, 1.0);
  }
  EXPECT_EQ(ink, 0);
  EXPECT_GT(title, 100);  // and the title is there
}

TEST_F(MapRenderer, HatchesTheNoFlyZonesUnderTheRoutes) {
  // A 200 m square zone in the middle of the field, the IoTDs near it dropped.
  Scenario zoned = scenario_;
  zoned.noFlyZones = {{"airfield", {{400, 400}, {600, 400}, {600, 600}, {400, 600}}, {}}};
  std::vector<Iotd> kept;
  for (const Iotd& d : zoned.iotds)
    if (d.position.x < 390 || d.position.x > 610 || d.position.y < 390 || d.position.y > 610) kept.push_back(d);
  zoned.iotds = kept;
  const ProblemData problem(zoned);
  const PlanReport report = evaluatePlan(problem, heuristics::solveNearestNeighbour(problem));
  auto reddish = [&](const Scenario& s, const PlanReport& r, const std::string& name) {
    const std::string path = (dir_ / name).string();
    render::renderMap(s, r, path);
    Pixels png;
    png.surface.reset(cairo_image_surface_create_from_png(path.c_str()));
    int count = 0;
    for (int y = 70; y < 850; ++y)
      for (int x = 165; x < 775; ++x) {
        const unsigned char* row = cairo_image_surface_get_data(png.surface.get()) + y * cairo_image_surface_get_stride(png.surface.get());
        const std::uint32_t argb = reinterpret_cast<const std::uint32_t*>(row)[x];
        const int red = (argb >> 16) & 0xff, green = (argb >> 8) & 0xff, blue = argb & 0xff;
        count += red > green + 60 && red > blue + 60;
      }
    return count;
  };
  Scenario bare = zoned;
  bare.noFlyZones.clear();
  const ProblemData bareProblem(bare);
  const int without = reddish(bare, evaluatePlan(bareProblem, heuristics::solveNearestNeighbour(bareProblem)), "bare.png");
  const int with = reddish(zoned, report, "zoned.png");
  EXPECT_GT(with, without + 2000) << with << " vs " << without;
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
