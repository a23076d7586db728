// The flown distances planners read round no-fly zones (geometry/FlightDistances.h): each pair,
// found when first asked, is the oracle's whole-table answer; the depot's row is that table's row
// exactly; threads asking at once all get the same numbers; a store too small to keep every pair
// still answers every pair right; what is known without a search is exactly that.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "geometry/FlightDistances.h"

namespace autowpt::geometry {
namespace {

/// A field of random boxes (and a star-shaped zone) and `count` clear stops, the first the depot.
struct Field {
  std::shared_ptr<const ClearPaths> paths;
  std::vector<Point> stops;
};

Field randomField(std::uint64_t seed, std::size_t count, double clearance) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Zone> zones;
  for (int k = 0; k < 10; ++k) {
    const double x = 900 * u(rng), y = 900 * u(rng), w = 20 + 60 * u(rng), h = 20 + 60 * u(rng);
    zones.push_back({"box", {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}}, {}});
  }
  Zone star{"star", {}, {}};
  for (int i = 0; i < 12; ++i) {
    const double angle = 2 * M_PI * i / 12, radius = i % 2 ? 25 : 60;
    star.outer.push_back({500 + radius * std::cos(angle), 500 + radius * std::sin(angle)});
  }
  zones.push_back(star);
  Field field;
  field.paths = std::make_shared<const ClearPaths>(zones, clearance);
  while (field.stops.size() < count) {
    const Point p{1000 * u(rng), 1000 * u(rng)};
    if (field.paths->clear(p)) field.stops.push_back(p);
  }
  return field;
}

}  // namespace

TEST(FlightDistances, EveryPairFoundWhenAskedIsTheWholeTablesAndTheDepotRowIsItsRowExactly) {
  for (double clearance : {0.0, 5.0}) {
    const Field field = randomField(4810, 120, clearance);
    const std::vector<double> table = field.paths->distanceTable(field.stops);
    const FlightDistances flights(field.paths, field.stops);
    const std::size_t n = field.stops.size();
    int detours = 0;
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const double expected = table[a * n + b], found = flights.distance(a, b);
        if (a == 0 || b == 0 || a == b) {
          EXPECT_EQ(found, expected) << a << " " << b;  // the same search, the same operations
        } else {
          ASSERT_TRUE(std::isfinite(found)) << a << " " << b;
          EXPECT_NEAR(found, expected, 1e-9 * expected) << "clearance " << clearance << ": " << a << " " << b;
        }
        EXPECT_EQ(found, flights.distance(b, a));
        const double dx = field.stops[a].x - field.stops[b].x, dy = field.stops[a].y - field.stops[b].y;
        detours += found > std::sqrt(dx * dx + dy * dy) * (1 + 1e-12);
      }
    EXPECT_GT(detours, 2000) << "the field should make many legs detour";
    EXPECT_EQ(flights.keptPairs(), (n - 1) * (n - 2) / 2);  // every pair once, the depot's apart
    // Asked for every pair at once, before any: the table itself, from either store.
    for (const auto store : {FlightDistances::Store::Grid, FlightDistances::Store::Hashed}) {
      const FlightDistances prepared(field.paths, field.stops, store);
      prepared.prepareEveryPair();
      for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = 0; b < n; ++b) EXPECT_EQ(prepared.distance(a, b), table[a * n + b]);
    }
  }
}

TEST(FlightDistances, ThreadsAskingAtOnceGetTheNumbersOneThreadGetsFromEitherStore) {
  const Field field = randomField(4811, 150, 5.0);
  const FlightDistances alone(field.paths, field.stops, FlightDistances::Store::Hashed);
  const std::size_t n = field.stops.size();
  std::vector<double> expected(n * n);
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) expected[a * n + b] = alone.distance(a, b);

  for (const auto store : {FlightDistances::Store::Grid, FlightDistances::Store::Hashed}) {
    const FlightDistances shared(field.paths, field.stops, store);
    std::vector<std::vector<double>> seen(4, std::vector<double>(n * n));
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < seen.size(); ++t)
      threads.emplace_back([&, t] {
        // Each thread its own order over the pairs, so that they meet on the same pairs.
        std::mt19937_64 rng(t);
        std::vector<std::size_t> order(n * n);
        for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
        std::shuffle(order.begin(), order.end(), rng);
        for (std::size_t k : order) seen[t][k] = shared.distance(k / n, k % n);
      });
    for (std::thread& t : threads) t.join();
    for (const auto& s : seen) EXPECT_EQ(s, expected);
    EXPECT_EQ(shared.keptPairs(), (n - 1) * (n - 2) / 2);
  }
}

TEST(FlightDistances, AStoreTooSmallForEveryPairStillAnswersEveryPairRight) {
  const Field field = randomField(4812, 80, 5.0);
  const FlightDistances roomy(field.paths, field.stops);
  const FlightDistances cramped(field.paths, field.stops, FlightDistances::Store::Hashed, 1);  // slots for about one pair a stop
  const std::size_t n = field.stops.size();
  for (int round = 0; round < 2; ++round)
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) ASSERT_EQ(cramped.distance(a, b), roomy.distance(a, b)) << a << " " << b;
  EXPECT_LT(cramped.keptPairs(), (n - 1) * (n - 2) / 2);
  EXPECT_GT(cramped.keptPairs(), 0u);
}

TEST(FlightDistances, WhatIsKnownWithoutASearchIsTheDistanceOrTheStraightLegNegatedFromEitherStore) {
  // Half the pairs asked (at random), then every row read without a search: a pair asked reads
  // its distance (a straight leg's to the bit, as the reader computes it), one not asked its
  // straight leg negated; leg() says which, and nothing more is found by reading.
  const Field field = randomField(4813, 90, 5.0);
  const std::size_t n = field.stops.size();
  for (const auto store : {FlightDistances::Store::Grid, FlightDistances::Store::Hashed}) {
    const FlightDistances flights(field.paths, field.stops, store);
    std::mt19937_64 rng(7);
    std::vector<char> asked(n * n, 0);
    for (std::size_t a = 1; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b)
        if (rng() % 2) asked[a * n + b] = asked[b * n + a] = 1, flights.distance(a, b);
    const std::size_t kept = flights.keptPairs();
    std::vector<int> every(n);
    for (std::size_t k = 0; k < n; ++k) every[k] = static_cast<int>(k);
    int straight = 0, detours = 0, unknown = 0;
    for (std::size_t a = 0; a < n; ++a) {
      std::vector<double> row(n);
      for (std::size_t b = 0; b < n; ++b) row[b] = std::sqrt(squaredDistance(field.stops[a], field.stops[b]));
      const std::vector<double> straightRow = row;
      flights.knownOrNegated(a, every.data(), n, row.data());
      for (std::size_t b = 0; b < n; ++b) {
        const bool known = a == 0 || b == 0 || a == b || asked[a * n + b];
        const FlightDistances::Leg leg = flights.leg(a, b);
        if (!known) {
          EXPECT_EQ(row[b], -straightRow[b]) << a << " " << b;
          EXPECT_EQ(leg, FlightDistances::Leg::Unknown);
          ++unknown;
          continue;
        }
        EXPECT_EQ(row[b], flights.distance(a, b)) << a << " " << b;
        EXPECT_NE(leg, FlightDistances::Leg::Unknown);
        if (leg == FlightDistances::Leg::Straight) {
          EXPECT_EQ(row[b], straightRow[b]);
          ++straight;
        }
        detours += row[b] > straightRow[b];
      }
    }
    EXPECT_EQ(flights.keptPairs(), kept) << "reading what is known found nothing new";
    EXPECT_GT(unknown, 1000);
    EXPECT_GT(detours, 300);
    if (store == FlightDistances::Store::Grid) {
      EXPECT_GT(straight, 1000);  // the hashed store says only Known
    }
    // Every pair prepared at once: every pair known.
    flights.prepareEveryPair();
    for (std::size_t a = 0; a < n; ++a) {
      std::vector<double> row(n);
      for (std::size_t b = 0; b < n; ++b) row[b] = std::sqrt(squaredDistance(field.stops[a], field.stops[b]));
      flights.knownOrNegated(a, every.data(), n, row.data());
      for (std::size_t b = 0; b < n; ++b) {
        EXPECT_NE(flights.leg(a, b), FlightDistances::Leg::Unknown);
        EXPECT_EQ(row[b], flights.distance(a, b)) << a << " " << b;
      }
    }
  }
}

}  // namespace autowpt::geometry
