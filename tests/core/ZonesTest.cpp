// No-fly zones' exact geometry (geometry/Zones.h): which zones are regions, inside, distance, and
// whether a leg enters one, on the awkward cases (edges, shared corners, holes, concave zones)
// and against dense sampling on random star-shaped zones.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/Zones.h"

namespace autowpt::geometry {
namespace {

Zone square(double x0, double y0, double side, std::string name = "square") {
  return {std::move(name), {{x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}}, {}};
}

TEST(Zones, AZoneIsASimplePolygonWithAreaAndHolesStrictlyInside) {
  EXPECT_EQ(zoneDefect(square(0, 0, 10)), "");
  Zone clockwise = square(0, 0, 10);
  std::reverse(clockwise.outer.begin(), clockwise.outer.end());
  EXPECT_EQ(zoneDefect(clockwise), "");
  EXPECT_EQ(zoneDefect({"line", {{0, 0}, {10, 0}}, {}}), "its polygon has fewer than 3 corners");
  EXPECT_EQ(zoneDefect({"flat", {{0, 0}, {5, 0}, {10, 0}}, {}}).substr(0, 11), "its polygon");
  EXPECT_NE(zoneDefect({"bowtie", {{0, 0}, {10, 10}, {10, 0}, {0, 10}}, {}}).find("crosses or touches itself"), std::string::npos);
  EXPECT_NE(zoneDefect({"twice", {{0, 0}, {10, 0}, {10, 0}, {0, 10}}, {}}).find("equal consecutive corners"), std::string::npos);
  EXPECT_NE(zoneDefect({"spike", {{0, 0}, {10, 0}, {20, 0}, {15, 0}, {10, 10}}, {}}).find("folds back"), std::string::npos);
  EXPECT_NE(zoneDefect({"nan", {{0, 0}, {NAN, 0}, {0, 10}}, {}}).find("finite"), std::string::npos);
  // Corners on a straight edge are allowed (surveyed polygons have them).
  EXPECT_EQ(zoneDefect({"collinear", {{0, 0}, {5, 0}, {10, 0}, {10, 10}, {0, 10}}, {}}), "");

  Zone courtyard = square(0, 0, 10);
  courtyard.holes = {{{2, 2}, {4, 2}, {4, 4}, {2, 4}}, {{6, 6}, {8, 6}, {8, 8}, {6, 8}}};
  EXPECT_EQ(zoneDefect(courtyard), "");
  Zone outside = courtyard;
  outside.holes = {{{12, 2}, {14, 2}, {14, 4}}};
  EXPECT_EQ(zoneDefect(outside), "its hole 1 is not strictly inside its polygon");
  Zone touching = courtyard;
  touching.holes = {{{0, 2}, {4, 2}, {4, 4}}};  // a corner on the outer edge
  EXPECT_EQ(zoneDefect(touching), "its hole 1 is not strictly inside its polygon");
  Zone overlapping = courtyard;
  overlapping.holes = {{{2, 2}, {5, 2}, {5, 5}, {2, 5}}, {{4, 4}, {7, 4}, {7, 7}, {4, 7}}};
  EXPECT_EQ(zoneDefect(overlapping), "its hole 2 overlaps or touches hole 1");
}

TEST(Zones, TheBoundaryBelongsToNoZoneAndAHoleIsFreeSpace) {
  Zone z = square(0, 0, 10);
  z.holes = {{{2, 2}, {4, 2}, {4, 4}, {2, 4}}};
  EXPECT_TRUE(insideZone({5, 5}, z));
  EXPECT_FALSE(insideZone({10, 5}, z));  // on an edge
  EXPECT_FALSE(insideZone({10, 10}, z));  // on a corner
  EXPECT_FALSE(insideZone({11, 5}, z));
  EXPECT_FALSE(insideZone({3, 3}, z));  // in the hole
  EXPECT_FALSE(insideZone({2, 3}, z));  // on the hole's edge
  EXPECT_DOUBLE_EQ(distanceToZone({15, 5}, z), 5.0);
  EXPECT_DOUBLE_EQ(distanceToZone({13, 14}, z), 5.0);  // to the corner (10, 10)
  EXPECT_DOUBLE_EQ(distanceToZone({5, 5}, z), 0.0);
  EXPECT_DOUBLE_EQ(distanceToZone({10, 5}, z), 0.0);
  EXPECT_DOUBLE_EQ(distanceToZone({3, 3.5}, z), 0.5);  // inside the hole, to its top edge
}

TEST(Zones, ALegEntersOnlyThroughTheInteriorNotAlongEdgesOrThroughCorners) {
  const Zone z = square(0, 0, 10);
  EXPECT_TRUE(legEntersZone({-5, 5}, {15, 5}, z));
  EXPECT_TRUE(legEntersZone({-5, 5}, {5, 5}, z));   // ends inside
  EXPECT_TRUE(legEntersZone({10, 5}, {5, 5}, z));   // from the boundary inwards
  EXPECT_FALSE(legEntersZone({0, -5}, {0, 15}, z));  // along an edge, past both corners
  EXPECT_FALSE(legEntersZone({2, 0}, {8, 0}, z));    // on an edge
  EXPECT_FALSE(legEntersZone({5, 15}, {15, 5}, z));  // through the corner (10, 10) only
  EXPECT_FALSE(legEntersZone({10, 5}, {20, 5}, z));  // from a stop on the boundary outwards
  EXPECT_FALSE(legEntersZone({-5, -5}, {-1, 20}, z));
  EXPECT_FALSE(legEntersZone({12, 12}, {12, 12}, z));
  EXPECT_TRUE(legEntersZone({5, 5}, {5, 5}, z));
  // Two zones touching at one corner: the diagonal through it enters neither.
  const Zone a = square(0, 0, 1, "a"), b = square(1, 1, 1, "b");
  EXPECT_FALSE(legEntersZone({0, 2}, {2, 0}, a));
  EXPECT_FALSE(legEntersZone({0, 2}, {2, 0}, b));
  EXPECT_TRUE(legEntersZone({0, 0.5}, {2, 1.5}, a));
  // A concave zone: a leg over its notch from outside to outside crosses the arm between.
  const Zone l{"L", {{0, 0}, {10, 0}, {10, 4}, {4, 4}, {4, 10}, {0, 10}}, {}};
  EXPECT_FALSE(legEntersZone({6, 6}, {9, 9}, l));   // in the notch
  EXPECT_TRUE(legEntersZone({6, 6}, {2, 12}, l));   // through the vertical arm
  EXPECT_FALSE(legEntersZone({4, 4}, {9, 9}, l));   // from the reflex corner into the notch
  EXPECT_TRUE(legEntersZone({4, 4}, {1, 1}, l));    // from the reflex corner into the zone
  EXPECT_FALSE(legEntersZone({4, 12}, {4, 4}, l));  // down the notch's edge to its corner
  // Holes: a courtyard is free; between two holes is the zone.
  Zone c = square(0, 0, 10);
  c.holes = {{{2, 2}, {4, 2}, {4, 4}, {2, 4}}, {{6, 6}, {8, 6}, {8, 8}, {6, 8}}};
  EXPECT_FALSE(legEntersZone({2.5, 2.5}, {3.5, 3.5}, c));
  EXPECT_TRUE(legEntersZone({3, 3}, {7, 7}, c));
  EXPECT_FALSE(legEntersZone({2, 3}, {2, 2.5}, c));  // along a hole's edge
}

/// A random star-shaped zone around (cx, cy): k corners at sorted angles and random radii.
Zone starZone(std::mt19937_64& rng, double cx, double cy) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int k = 3 + static_cast<int>(unit(rng) * 10);
  std::vector<double> angles;
  for (int i = 0; i < k; ++i) angles.push_back(unit(rng) * 2 * M_PI);
  std::sort(angles.begin(), angles.end());
  Zone z{"star", {}, {}};
  for (double a : angles) {
    const double r = 20 + 80 * unit(rng);
    z.outer.push_back({cx + r * std::cos(a), cy + r * std::sin(a)});
  }
  return z;
}

TEST(Zones, OnRandomStarZonesALegEntersExactlyWhenDenseSamplingFindsItInside) {
  std::mt19937_64 rng(48);
  std::uniform_real_distribution<double> coordinate(-150.0, 150.0);
  int entering = 0, checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Zone z = starZone(rng, 0, 0);
    if (!zoneDefect(z).empty()) continue;
    for (int leg = 0; leg < 20; ++leg) {
      const Point a{coordinate(rng), coordinate(rng)}, b{coordinate(rng), coordinate(rng)};
      bool sampledInside = false;
      for (int s = 0; s <= 4000 && !sampledInside; ++s) {
        const double t = s / 4000.0;
        sampledInside = insideZone({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}, z);
      }
      const bool enters = legEntersZone(a, b, z);
      ++checked;
      entering += enters;
      // Sampling cannot see a crossing thinner than its step, so a reported entry without an
      // inside sample must be a sliver: the leg passes within a step of the boundary on both sides.
      if (sampledInside) {
        EXPECT_TRUE(enters) << "trial " << trial << " leg " << leg;
      }
      if (enters && !sampledInside) {
        const double step = std::hypot(b.x - a.x, b.y - a.y) / 4000.0;
        bool nearBoundary = false;
        for (int s = 0; s <= 4000 && !nearBoundary; ++s) {
          const double t = s / 4000.0;
          nearBoundary = distanceToZone({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)}, z) <= step;
        }
        EXPECT_TRUE(nearBoundary) << "trial " << trial << " leg " << leg;
      }
    }
  }
  EXPECT_GT(checked, 4000);
  EXPECT_GT(entering, checked / 10);  // the cases are not all of one kind
  EXPECT_LT(entering, checked - checked / 10);
}

}  // namespace
}  // namespace autowpt::geometry
