#include "search/LocalSearch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "TestScenarios.h"
#include "generate/Generator.h"
#include "system/Parallel.h"
#include "heuristics/SolverRegistry.h"
#include "io/ScenarioLoader.h"
#include "search/Improver.h"
#include "system/Random.h"
#include "system/Verifier.h"
#include "geometry/Zones.h"

namespace autowpt {
namespace {

using testing::iotd;
using testing::paperScenario;

/// A poor but feasible start: IoTDs in random order, each appended to the current route while
/// it fits, else a new route.
Plan randomFeasiblePlan(const ProblemData& problem, Rng& rng) {
  std::vector<std::size_t> order(problem.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  Plan plan;
  for (std::size_t i : order) {
    if (!plan.routes.empty()) {
      Route extended = plan.routes.back();
      extended.iotds.push_back(i);
      Plan trial;
      trial.routes = {extended};
      const PlanReport r = evaluatePlan(problem, trial);
      if (r.routes[0].energyJ <= problem.batteryJ() && units::mbToBits(r.routes[0].dataMb) <= problem.storageBits()) {
        plan.routes.back() = extended;
        continue;
      }
    }
    plan.routes.push_back(Route{{i}});
  }
  return plan;
}

/// An axis-aligned rectangular no-fly zone from (x0, y0) to (x1, y1).
NoFlyZone wall(double x0, double y0, double x1, double y1) { return NoFlyZone{"wall", {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}, {}}; }

/// Keeps the IoTDs more than `margin` m from every zone of s (clear of the clearance).
void dropIotdsNearZones(Scenario& s, double margin) {
  std::vector<Iotd> clear;
  for (const Iotd& d : s.iotds) {
    bool outside = true;
    for (const NoFlyZone& z : s.noFlyZones) outside = outside && geometry::distanceToZone(d.position, z) > margin;
    if (outside) clear.push_back(d);
  }
  s.iotds = clear;
}

Scenario randomSmallScenario(Rng& rng, int trial) {
  auto settings = generate::paperPreset();
  settings.n = 1 + rng.below(30);
  settings.uav.storageMb = rng.uniform() < 0.5 ? 2.0 + rng.uniform(0.0, 3.0) : 150.0;   // tight or loose
  settings.uav.batteryMah = rng.uniform() < 0.5 ? 820.0 + rng.uniform(0.0, 300.0) : 2200.0;
  return generate::generateScenario(settings, static_cast<std::uint64_t>(trial));
}

double energyOf(const ProblemData& problem, const Plan& plan) { return evaluatePlan(problem, plan).totalEnergyJ; }

/// A poor feasible start drawn from its own seed.
Plan randomStart(const ProblemData& problem, int seed) {
  Rng startRng(static_cast<std::uint64_t>(seed));
  return randomFeasiblePlan(problem, startRng);
}

/// The property tests' case: a random small scenario, its data, and a poor feasible start
/// drawn from its own seed. Bound by name: `const auto& [scenario, problem, data, start] = …`.
struct SmallCase {
  Scenario scenario;
  ProblemData problem;
  search::SearchData data;
  Plan start;
  SmallCase(Rng& rng, int scenarioSeed, int startSeed)
      : scenario(randomSmallScenario(rng, scenarioSeed)), problem(scenario), data(problem), start(randomStart(problem, startSeed)) {}
  SmallCase(const SmallCase&) = delete;  // problem and data may refer to the members before them
};

struct OperatorCase {
  const char* name;
  search::LocalSearchOptions options;
};

search::LocalSearchOptions only(bool relocate, bool swap, bool twoOpt, bool twoOptStar, bool swapStar) {
  search::LocalSearchOptions o;
  o.relocate = relocate;
  o.swap = swap;
  o.twoOpt = twoOpt;
  o.twoOptStar = twoOptStar;
  o.swapStar = swapStar;
  return o;
}

TEST(LocalSearchProperty, EveryOperatorKeepsPlansFeasibleAndNeverWorsensAStep) {
  const OperatorCase cases[] = {
      {"relocate", only(true, false, false, false, false)}, {"swap", only(false, true, false, false, false)},
      {"2-opt", only(false, false, true, false, false)},    {"2-opt*", only(false, false, false, true, false)},
      {"swap*", only(false, false, false, false, true)},    {"all", search::LocalSearchOptions{}},
  };
  Rng rng(99);
  std::size_t movesSeen = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const auto& [scenario, problem, data, start] = SmallCase(rng, trial, trial);
    ASSERT_TRUE(verifyPlan(scenario, start).ok());
    for (const OperatorCase& c : cases) {
      auto runOnce = [&](bool check) {
        search::SearchSolution solution(data, start);
        search::LocalSearch ls(data, search::nearestNeighbours(data, 10), c.options);
        if (check)
          ls.setObserver([&](search::MoveKind kind, double before, double after, const search::SearchSolution& s) {
            ++movesSeen;
            EXPECT_LT(after, before) << c.name << " / " << search::moveName(kind) << " trial " << trial;
            const Verification v = verifyPlan(scenario, s.toPlan());
            ASSERT_TRUE(v.ok()) << c.name << " / " << search::moveName(kind) << " trial " << trial << ": "
                                << v.violations.front();
          });
        Rng searchRng(7);
        ls.run(solution, searchRng);
        return solution.toPlan();
      };
      const Plan result = runOnce(true);
      EXPECT_LE(energyOf(problem, result), energyOf(problem, start) + 1e-9) << c.name;
      EXPECT_EQ(runOnce(false).routes, result.routes) << c.name << ": not deterministic, trial " << trial;
    }
  }
  EXPECT_GT(movesSeen, 2000u);  // the operators really fired
}

/// Whether every route of `plan` fits the UAV, and the plan's energy (+∞ where one does not).
double feasibleEnergy(const ProblemData& problem, const Plan& plan) {
  const PlanReport report = evaluatePlan(problem, plan);
  for (const RouteReport& r : report.routes)
    if (r.energyJ > problem.batteryJ() || units::mbToBits(r.dataMb) > problem.storageBits()) return INFINITY;
  return report.totalEnergyJ;
}

TEST(LocalSearchProperty, AtALocalOptimumNoRelocateOrSwapImprovesByBruteForce) {
  // The strict search settles most candidates on storage and their boundary arcs before it
  // prices routes. Those shortcuts must never hide an improving move: with every IoTD a
  // neighbour of every other, enumerate each relocate (segments of 1–3, both orientations, to
  // any place of a non-empty route) and each swap (segments of 1–2 between routes) of the
  // optimum on whole plans, and find none that improves.
  Rng rng(2024);
  int tight = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto& [scenario, problem, data, start] = SmallCase(rng, 5000 + trial, trial);
    // The optimum of one operator alone, so that the other cannot cover for it.
    auto optimumOf = [&](bool relocate, bool swap) {
      search::SearchSolution solution(data, start);
      search::LocalSearch ls(data, search::nearestNeighbours(data, data.numClients()), only(relocate, swap, false, false, false));
      Rng searchRng(3);
      ls.run(solution, searchRng);
      return solution.toPlan();
    };
    {
      const Plan optimum = optimumOf(true, false);
      const double energy = feasibleEnergy(problem, optimum);
      ASSERT_TRUE(std::isfinite(energy));
      const double tolerance = 1e-6 * std::max(1.0, energy);
      tight += optimum.routes.size() > 1;
      const auto& routes = optimum.routes;
      for (std::size_t ra = 0; ra < routes.size(); ++ra) {
        const auto& from = routes[ra].iotds;
        for (std::size_t first = 0; first < from.size(); ++first)
          for (std::size_t length = 1; length <= 3 && first + length <= from.size(); ++length) {
            std::vector<std::size_t> segment(from.begin() + static_cast<long>(first), from.begin() + static_cast<long>(first + length));
            for (int reversed = 0; reversed < 2; ++reversed) {
              if (reversed) std::reverse(segment.begin(), segment.end());
              for (std::size_t rb = 0; rb < routes.size(); ++rb) {
                Plan moved = optimum;
                auto& source = moved.routes[ra].iotds;
                source.erase(source.begin() + static_cast<long>(first), source.begin() + static_cast<long>(first + length));
                if (moved.routes[rb].iotds.empty()) continue;
                for (std::size_t at = 0; at <= moved.routes[rb].iotds.size(); ++at) {
                  Plan candidate = moved;
                  auto& target = candidate.routes[rb].iotds;
                  target.insert(target.begin() + static_cast<long>(at), segment.begin(), segment.end());
                  EXPECT_GE(feasibleEnergy(problem, candidate), energy - tolerance)
                      << "trial " << trial << ": relocating " << length << " IoTDs from route " << ra << " to route " << rb << " improves";
                }
              }
            }
          }
      }
    }
    {
      const Plan optimum = optimumOf(false, true);
      const double energy = feasibleEnergy(problem, optimum);
      ASSERT_TRUE(std::isfinite(energy));
      const double tolerance = 1e-6 * std::max(1.0, energy);
      const auto& routes = optimum.routes;
      for (std::size_t ra = 0; ra < routes.size(); ++ra)
        for (std::size_t rb = ra + 1; rb < routes.size(); ++rb)
          for (std::size_t i = 0; i < routes[ra].iotds.size(); ++i)
            for (std::size_t j = 0; j < routes[rb].iotds.size(); ++j)
              for (std::size_t la = 1; la <= 2 && i + la <= routes[ra].iotds.size(); ++la)
                for (std::size_t lb = 1; lb <= 2 && j + lb <= routes[rb].iotds.size(); ++lb) {
                  Plan swapped = optimum;
                  auto& a = swapped.routes[ra].iotds;
                  auto& b = swapped.routes[rb].iotds;
                  const std::vector<std::size_t> fromA(a.begin() + static_cast<long>(i), a.begin() + static_cast<long>(i + la));
                  const std::vector<std::size_t> fromB(b.begin() + static_cast<long>(j), b.begin() + static_cast<long>(j + lb));
                  a.erase(a.begin() + static_cast<long>(i), a.begin() + static_cast<long>(i + la));
                  a.insert(a.begin() + static_cast<long>(i), fromB.begin(), fromB.end());
                  b.erase(b.begin() + static_cast<long>(j), b.begin() + static_cast<long>(j + lb));
                  b.insert(b.begin() + static_cast<long>(j), fromA.begin(), fromA.end());
                  EXPECT_GE(feasibleEnergy(problem, swapped), energy - tolerance) << "trial " << trial << ": a swap improves";
                }
    }
  }
  EXPECT_GT(tight, 80);  // most trials have several routes to move IoTDs between
}

TEST(LocalSearchProperty, AtASwapStarOptimumNoExchangeImprovesByBruteForceWithOrWithoutZones) {
  // SWAP* exchanges u of one route with v of another, each to its best place in the other. Round
  // no-fly zones it reads (lazily, the default) only the distances straight-line bounds do not
  // settle, or every distance of a route pair: the same moves; and at its optimum, enumerate
  // every exchange with every pair of places and find none that improves, bare or with walls.
  Rng rng(4821);
  int zonedTrials = 0, exchangesChecked = 0;
  for (int trial = 0; trial < 180; ++trial) {
    Scenario scenario = randomSmallScenario(rng, 6000 + trial);
    const bool zoned = trial % 3 != 0, lazy = trial % 3 == 2;
    if (zoned) {
      // Walls across the field, so that many legs detour.
      scenario.noFlyZones = {wall(300, 250, 600, 310), wall(150, 450, 210, 850), wall(450, 500, 510, 950), wall(700, 100, 760, 600)};
      scenario.clearanceM = 5.0;
      dropIotdsNearZones(scenario, 6.0);
      if (scenario.iotds.size() < 2) continue;
      ++zonedTrials;
    }
    const ProblemData problem(scenario);
    const search::SearchData data(problem);
    search::SearchSolution solution(data, randomStart(problem, trial));
    search::LocalSearchOptions options = only(false, false, false, false, true);
    options.swapStarNeighbours = data.numClients();  // every two routes are tried
    options.lazySwapStarAbove = lazy ? 0 : 1 << 30;
    // Every other client a neighbour, in index order: every two routes are tried, and no
    // distance is read before the search (nearestNeighbours would read them all).
    auto everyOther = [](int clients) {
      std::vector<std::vector<int>> lists(static_cast<std::size_t>(clients) + 1);
      for (int u = 1; u <= clients; ++u)
        for (int v = 1; v <= clients; ++v)
          if (v != u) lists[static_cast<std::size_t>(u)].push_back(v);
      return lists;
    };
    search::LocalSearch ls(data, everyOther(data.numClients()), options);
    Rng searchRng(5);
    ls.run(solution, searchRng);
    const Plan optimum = solution.toPlan();
    if (lazy) {
      // The same moves as reading every distance, from fresh distances (none known yet).
      const ProblemData fresh(scenario);
      const search::SearchData freshData(fresh);
      search::SearchSolution eager(freshData, randomStart(fresh, trial));
      search::LocalSearchOptions every = options;
      every.lazySwapStarAbove = 1 << 30;
      search::LocalSearch eagerSearch(freshData, everyOther(freshData.numClients()), every);
      Rng eagerRng(5);
      eagerSearch.run(eager, eagerRng);
      const Plan eagerPlan = eager.toPlan();
      ASSERT_EQ(eagerPlan.routes.size(), optimum.routes.size()) << "trial " << trial;
      for (std::size_t r = 0; r < optimum.routes.size(); ++r) EXPECT_EQ(eagerPlan.routes[r].iotds, optimum.routes[r].iotds) << "trial " << trial;
    }
    const double energy = feasibleEnergy(problem, optimum);
    ASSERT_TRUE(std::isfinite(energy));
    const double tolerance = 1e-6 * std::max(1.0, energy);
    const auto& routes = optimum.routes;
    for (std::size_t ra = 0; ra < routes.size(); ++ra)
      for (std::size_t rb = ra + 1; rb < routes.size(); ++rb)
        for (std::size_t i = 0; i < routes[ra].iotds.size(); ++i)
          for (std::size_t j = 0; j < routes[rb].iotds.size(); ++j) {
            std::vector<std::size_t> a = routes[ra].iotds, b = routes[rb].iotds;
            const std::size_t u = a[i], v = b[j];
            a.erase(a.begin() + static_cast<long>(i));
            b.erase(b.begin() + static_cast<long>(j));
            for (std::size_t at = 0; at <= a.size(); ++at)
              for (std::size_t bt = 0; bt <= b.size(); ++bt) {
                Plan exchanged = optimum;
                auto& newA = exchanged.routes[ra].iotds;
                auto& newB = exchanged.routes[rb].iotds;
                newA = a, newB = b;
                newA.insert(newA.begin() + static_cast<long>(at), v);
                newB.insert(newB.begin() + static_cast<long>(bt), u);
                ++exchangesChecked;
                EXPECT_GE(feasibleEnergy(problem, exchanged), energy - tolerance)
                    << "trial " << trial << (zoned ? lazy ? " (zoned, lazy)" : " (zoned)" : "") << ": exchanging " << u << " and " << v
                    << " improves";
              }
          }
  }
  EXPECT_GT(zonedTrials, 100);
  EXPECT_GT(exchangesChecked, 10000);
}

TEST(LocalSearchProperty, ImprovementWithPerturbationIsFeasibleNeverWorseAndDeterministic) {
  // Every perturbation: the related IoTDs (the default), strings (SISR), both at random, and
  // route elimination alone (every perturbation empties a route through penalised descents),
  // the related ruin with a neighbourhood that grows from 2 to 20 over the iterations, and
  // acceptance by the outcomes' spread with restarts from the elite after every few stalls.
  struct Variant {
    search::RuinKind ruin;
    double eliminationRate;
    int trials;
    int neighboursEarly = 0;
    double spreadThreshold = 0.0;
    double restartAfter = 0.0;
  };
  const std::vector<Variant> variants = {{search::RuinKind::Related, 0.0, 120}, {search::RuinKind::Strings, 0.0, 80},
                                         {search::RuinKind::Mixed, 0.1, 80},    {search::RuinKind::Related, 1.0, 80},
                                         {search::RuinKind::Related, 0.1, 80, 2}, {search::RuinKind::Related, 0.1, 80, 0, 2.0, 0.1}};
  for (std::size_t k = 0; k < variants.size(); ++k) {
    Rng rng(static_cast<std::uint64_t>(5 + k));
    for (int trial = 0; trial < variants[k].trials; ++trial) {
      const auto& [scenario, problem, data, start] = SmallCase(rng, 1000 + 1000 * static_cast<int>(k) + trial, trial);
      search::ImproveOptions options;
      options.maxIterations = 40;
      options.seed = static_cast<std::uint64_t>(trial);
      options.ruin = variants[k].ruin;
      options.eliminationRate = variants[k].eliminationRate;
      options.neighboursEarly = variants[k].neighboursEarly;
      options.spreadThreshold = variants[k].spreadThreshold;
      options.restartAfter = variants[k].restartAfter;
      const Plan a = search::improvePlan(problem, start, options);
      const Plan b = search::improvePlan(problem, start, options);
      const Verification v = verifyPlan(scenario, a);
      ASSERT_TRUE(v.ok()) << "variant " << k << ": " << v.violations.front();
      EXPECT_LE(energyOf(problem, a), energyOf(problem, start) + 1e-9);
      EXPECT_EQ(a.routes, b.routes);
      for (const Route& r : a.routes) EXPECT_FALSE(r.iotds.empty());
    }
  }
}

TEST(SearchSolution, TouchedAreTheClientsWhoseNeighboursChanged) {
  // Nine IoTDs on a line; one route 1…9 (client numbers are IoTD index + 1).
  std::vector<Iotd> devices;
  for (int i = 0; i < 9; ++i) devices.push_back(iotd("d" + std::to_string(i), 100.0 * (i + 1), 0.0, 0.5));
  const Scenario scenario = paperScenario(devices);
  const ProblemData problem(scenario);
  const search::SearchData data(problem);
  Plan plan;
  plan.routes = {Route{{0, 1, 2, 3, 4, 5, 6, 7, 8}}};
  search::SearchSolution s(data, plan);
  EXPECT_EQ(s.takeTouched().size(), 9u);  // every client is new
  EXPECT_TRUE(s.takeTouched().empty());   // taken once
  // Reversing 3…5 keeps 4's neighbours (3 and 5, the other way round): 2, 3, 5, 6 changed.
  s.setRoute(0, {0, 1, 2, 5, 4, 3, 6, 7, 8, 9, 0});
  std::vector<int> touched = s.takeTouched();
  std::sort(touched.begin(), touched.end());
  EXPECT_EQ(touched, (std::vector<int>{2, 3, 5, 6}));
  // Removing 8 touches its neighbours 7 and 9 (and 8 is no longer routed).
  s.removeClients({8});
  touched = s.takeTouched();
  std::sort(touched.begin(), touched.end());
  EXPECT_EQ(touched, (std::vector<int>{7, 9}));
  // A restored copy has nothing pending.
  search::SearchSolution copy(data, plan);
  copy.restore(s);
  EXPECT_TRUE(copy.takeTouched().empty());
}

TEST(LocalSearchProperty, TheSearchAroundChangesRepairsWhatAPerturbationBroke) {
  // From a local optimum, move a few IoTDs to the far end of their route; the search that
  // looks only around them must undo most of the damage, move by improving feasible move.
  Rng rng(17);
  int perturbed = 0, repaired = 0;
  for (int trial = 0; trial < 60; ++trial) {
    auto settings = generate::paperPreset();
    settings.n = 40 + rng.below(60);
    settings.uav.storageMb = 8.0;  // several routes
    const Scenario scenario = generate::generateScenario(settings, 3000 + static_cast<std::uint64_t>(trial));
    const ProblemData problem(scenario);
    const search::SearchData data(problem);
    Rng searchRng(static_cast<std::uint64_t>(trial));
    search::SearchSolution solution(data, randomFeasiblePlan(problem, searchRng));
    search::LocalSearch ls(data, search::nearestNeighbours(data, 20));
    ls.run(solution, searchRng);
    solution.dropEmptyRoutes();
    const double optimum = solution.energyJ();
    if (solution.numRoutes() < 2 || solution.route(0).numClients() < 3) continue;
    ++perturbed;
    // Route 0's first three IoTDs go to its end, in reverse (storage is unchanged).
    const search::SearchRoute& from = solution.route(0);
    std::vector<int> visits{0};
    for (int p = 4; p < from.endPosition(); ++p) visits.push_back(from.at(p));
    for (int p = 3; p >= 1; --p) visits.push_back(from.at(p));
    visits.push_back(0);
    solution.setRoute(0, visits);
    if (!data.fits(solution.route(0).whole()) || solution.energyJ() <= optimum + 1.0) {
      --perturbed;
      continue;
    }
    const double broken = solution.energyJ();
    ls.setObserver([&](search::MoveKind, double before, double after, const search::SearchSolution& s) {
      EXPECT_LT(after, before) << "trial " << trial;
      ASSERT_TRUE(verifyPlan(scenario, s.toPlan()).ok()) << "trial " << trial;
    });
    ls.runAroundChanges(solution, searchRng);
    EXPECT_LT(solution.energyJ(), broken) << "trial " << trial;
    EXPECT_TRUE(solution.takeTouched().empty()) << "every touched client was searched";
    if (solution.energyJ() <= optimum + 0.5 * (broken - optimum)) ++repaired;
  }
  EXPECT_GT(perturbed, 30);
  EXPECT_GT(repaired, perturbed * 3 / 4);  // most perturbations are mostly undone
}

TEST(LocalSearch, ANeighbourLimitSearchesOnlyTheNearestAndStaysFeasible) {
  // The improver's growing neighbourhood: with a limit of 1 node moves test each client's one
  // nearest neighbour instead of 10, so a descent costs a fraction of the work (an ignored
  // limit gives the same descent and the same work), and still only improves feasibly.
  search::LocalSearchOptions nodeMoves;
  nodeMoves.swapStar = false;  // work() then counts node moves alone
  Rng rng(17);
  std::size_t limitedWork = 0, fullWork = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const auto& [scenario, problem, data, start] = SmallCase(rng, trial, trial);
    for (const bool limited : {true, false}) {
      search::SearchSolution solution(data, start);
      search::LocalSearch ls(data, search::nearestNeighbours(data, 10), nodeMoves);
      if (limited) ls.setNeighbourLimit(1);
      Rng searchRng(7);
      ls.run(solution, searchRng);
      const Plan plan = solution.toPlan();
      ASSERT_TRUE(verifyPlan(scenario, plan).ok()) << "trial " << trial;
      EXPECT_LE(energyOf(problem, plan), energyOf(problem, start) + 1e-9);
      (limited ? limitedWork : fullWork) += ls.work();
    }
  }
  EXPECT_LT(2 * limitedWork, fullWork);
}

TEST(LocalSearch, TwoOptUncrossesTwoCrossingEdges) {
  // depot (0,0) → A (100,0) → C (0,100) → B (100,100) → depot: A–C and B–depot cross.
  const Scenario s = paperScenario({iotd("A", 100, 0, 0.2), iotd("B", 100, 100, 0.2), iotd("C", 0, 100, 0.2)});
  const ProblemData problem(s);
  const search::SearchData data(problem);
  Plan crossing;
  crossing.routes = {Route{{0, 2, 1}}};
  search::SearchSolution solution(data, crossing);
  search::LocalSearch ls(data, search::nearestNeighbours(data, 2), only(false, false, true, false, false));
  std::vector<search::MoveKind> moves;
  ls.setObserver([&](search::MoveKind kind, double, double, const search::SearchSolution&) { moves.push_back(kind); });
  Rng rng(1);
  ls.run(solution, rng);
  const auto route = solution.toPlan().routes.at(0).iotds;
  EXPECT_TRUE(route == (std::vector<std::size_t>{0, 1, 2}) || route == (std::vector<std::size_t>{2, 1, 0}));
  ASSERT_FALSE(moves.empty());
  EXPECT_EQ(moves.front(), search::MoveKind::TwoOpt);
  EXPECT_NEAR(solution.route(0).distanceM(), 400.0, 1e-9);  // the square's perimeter
}

TEST(LocalSearch, RelocateMovesAnIotdToTheRouteItIsNextTo) {
  // Route 1 serves a cluster near (900, 100) and a stray X at (110, 900); route 2 serves a
  // cluster around (100, 900). X belongs in route 2. Storage (1.6 MB, three IoTDs) keeps the
  // two clusters from merging into one route.
  Scenario s = paperScenario({iotd("e1", 900, 100, 0.5), iotd("e2", 920, 120, 0.5), iotd("X", 110, 900, 0.5),
                              iotd("n1", 100, 880, 0.5), iotd("n2", 120, 910, 0.5)});
  s.uav.storageMb = 1.6;
  const ProblemData problem(s);
  const search::SearchData data(problem);
  Plan start;
  start.routes = {Route{{0, 1, 2}}, Route{{3, 4}}};
  search::SearchSolution solution(data, start);
  search::LocalSearch ls(data, search::nearestNeighbours(data, 4), only(true, false, false, false, false));
  Rng rng(1);
  ls.run(solution, rng);
  const int x = 3;  // node id of IoTD 2
  EXPECT_EQ(solution.routeOf(x), solution.routeOf(4));  // with n1
  EXPECT_NE(solution.routeOf(x), solution.routeOf(1));  // away from e1
  EXPECT_EQ(solution.routeOf(1), solution.routeOf(2));
}

TEST(LocalSearch, EmptiedRoutesDisappear) {
  // Three IoTDs close together, one UAV each: relocation empties two of the routes.
  const Scenario s = paperScenario({iotd("a", 500, 500, 0.3), iotd("b", 510, 500, 0.3), iotd("c", 500, 510, 0.3)});
  const ProblemData problem(s);
  Plan start;
  start.routes = {Route{{0}}, Route{{1}}, Route{{2}}};
  const Plan improved = search::improvePlan(problem, start, search::ImproveOptions{});
  EXPECT_EQ(improved.routes.size(), 1u);
  EXPECT_TRUE(verifyPlan(s, improved).ok());
}

TEST(LocalSearch, RoutesDoNotPileUpOverManyPerturbations) {
  // X-n101-k25 (tight capacities: recreate often finds no room and opens a route). Before
  // emptied routes were dropped, 1 000 iterations held far more routes than the plan and grew in time
  // and memory; now the working plan stays near the plan's own route count.
  const Scenario s = io::loadScenario(AUTOWPT_BENCH_DATA "/cvrplib/X-n101-k25.vrp");
  const ProblemData problem(s);
  const Plan start = heuristics::solveClassical("savings", problem, {});
  search::ImproveOptions options;
  options.maxIterations = 1000;
  search::ImproveStats stats;
  const Plan improved = search::improvePlan(problem, start, options, &stats);
  EXPECT_TRUE(verifyPlan(s, improved).ok());
  EXPECT_EQ(stats.iterations, 1000u);
  EXPECT_LE(stats.peakRoutes, improved.routes.size() + 10) << "routes piled up: " << stats.peakRoutes;
}

TEST(LocalSearch, RoundOffOfHugeEnergiesIsNoImprovement) {
  // Found by the property test: a noisy uplink (8 dBm) makes each hover cost ~1e10 J, so a
  // move's computed gain carries round-off of ~1e-6 J; with a fixed 1e-7 J floor two moves
  // undid each other for ever. The floor is now relative to the plan's energy.
  const Scenario s = io::loadScenario(AUTOWPT_TEST_DATA "/good/huge-hover-energy.json");
  const ProblemData problem(s);
  search::ImproveOptions options;
  options.timeLimitSeconds = 20.0;  // before the fix: the first descent never ended, it would run out this clock
  options.maxIterations = 30;
  search::ImproveStats stats;
  const Plan improved = search::improvePlan(problem, heuristics::solveClassical("nearest", problem, {}), options, &stats);
  EXPECT_TRUE(verifyPlan(s, improved).ok());
  EXPECT_EQ(stats.iterations, 30u);
  EXPECT_LT(stats.movesToLocalOptimum, 1000u);
}

TEST(LocalSearch, RespectsTheBatteryWhenMergingWouldBeShorter) {
  // Two far IoTDs: one route would be shorter than two, but the battery only allows one each.
  Scenario s = paperScenario({iotd("a", 700, 700, 0.3), iotd("b", 720, 700, 0.3)});
  // Alone b needs 2·1004.0 m · 7.5 J/m + 14.1 J = 15077 J; together 2013.95 m → 15132.8 J.
  s.uav.batteryMah = 15100.0 / (3.6 * 7.4);
  validateScenario(s, "t");
  const ProblemData problem(s);
  Plan start;
  start.routes = {Route{{0}}, Route{{1}}};
  search::ImproveOptions options;
  options.maxIterations = 20;
  const Plan improved = search::improvePlan(problem, start, options);
  EXPECT_EQ(improved.routes.size(), 2u);
}

}  // namespace
}  // namespace autowpt

namespace autowpt {
namespace {

TEST(NeighbourLists, TheGridGivesTheListsOfTheFullScanOnEveryKindOfField) {
  // Loose and clustered fields, CVRPLIB-style rounded distances (ties), a lattice (many equal
  // distances), duplicated positions and a collinear field: the grid search must equal the scan.
  for (int kind = 0; kind < 5; ++kind) {
    auto settings = generate::paperPreset();
    settings.n = 1200;
    Scenario s = generate::generateScenario(settings, 50 + static_cast<std::uint64_t>(kind));
    for (std::size_t i = 0; i < s.iotds.size(); ++i) {
      Point& q = s.iotds[i].position;
      if (kind == 1) q = {std::floor(q.x / 10.0) * 10.0, std::floor(q.y / 10.0) * 10.0};      // a lattice
      if (kind == 2) s.distanceRule = DistanceRule::RoundedEuclidean;                       // ties by rounding
      if (kind == 3 && i % 3 == 0) q = s.iotds[i / 2].position;                            // duplicates
      if (kind == 4) q = {q.x, 500.0};                                                      // collinear
    }
    const ProblemData problem(s);
    const search::SearchData data(problem);
    for (int k : {1, 40, 100}) EXPECT_EQ(search::nearestNeighbours(data, k), search::nearestNeighboursByScan(data, k)) << "kind " << kind << " k " << k;
  }
}

TEST(LocalSearchProperty, SwapStarsCacheOfPlacesChangesNoPlanWithOrWithoutZones) {
  // The cache is keyed by a route's visits, so restores to older plans (restarts from the
  // elite, rejected perturbations) and route elimination must never read a stale entry: whole
  // improvements with restarts and eliminations give the same plans with and without it, bare,
  // and round zones with the lazy SWAP* (bounds kept) and the eager one.
  for (int kind = 0; kind < 3; ++kind) {
    auto settings = generate::paperPreset();
    settings.n = 250;
    settings.uav.storageMb = 40.0;  // routes of about 15 IoTDs: many route pairs
    Scenario s = generate::generateScenario(settings, 90 + static_cast<std::uint64_t>(kind));
    if (kind > 0) {
      s.noFlyZones = {wall(300, 250, 600, 310), wall(150, 450, 210, 850), wall(700, 100, 760, 600)};
      s.clearanceM = 2.0;
      dropIotdsNearZones(s, 3.0);
    }
    const ProblemData problem(s);
    const Plan start = randomStart(problem, 7 + kind);
    for (std::uint64_t seed : {1u, 2u}) {
      search::ImproveOptions options;
      options.maxIterations = 150;
      options.seed = seed;
      options.restartAfter = 0.05;
      options.eliminationRate = 0.3;
      options.moves.lazySwapStarAbove = kind == 2 ? 1 << 30 : 0;
      search::ImproveOptions uncached = options;
      uncached.moves.cacheSwapStarPlaces = false;
      const Plan cached = search::improvePlan(problem, start, options);
      const Plan computed = search::improvePlan(ProblemData(s), start, uncached);
      EXPECT_EQ(cached.routes, computed.routes) << "kind " << kind << " seed " << seed;
      const Verification v = verifyPlan(s, cached);
      EXPECT_TRUE(v.ok()) << v.violations.front();
    }
  }
}

TEST(NeighbourLists, RoundNoFlyZonesTheListsAreTheFlownScansAndFindFewerDistances) {
  // Round zones the lists come from the nearest by straight distance, finding a flown distance
  // only where it can be among the k least: the same lists as scanning every flown distance,
  // at N = 300 (scan) and 1 200 (rings), with duplicated positions, and beside a long wall whose
  // far side holds most of a stop's straight neighbours (then every client is bounded).
  for (int kind = 0; kind < 3; ++kind) {
    auto settings = generate::paperPreset();
    settings.n = kind == 1 ? 1200 : 300;
    Scenario s = generate::generateScenario(settings, 60 + static_cast<std::uint64_t>(kind));
    s.noFlyZones = {wall(300, 250, 600, 310), wall(150, 450, 210, 850), wall(700, 100, 760, 600)};
    if (kind == 2) {
      // A wall along y = 500 from x = 40 to 990, the IoTDs in a band a few metres either side.
      s.noFlyZones = {wall(40, 497, 990, 503)};
      for (std::size_t i = 0; i < s.iotds.size(); ++i)
        s.iotds[i].position = {40.0 + 0.9 * s.iotds[i].position.x, i % 2 ? 490.0 - 0.02 * s.iotds[i].position.y : 510.0 + 0.02 * s.iotds[i].position.y};
    }
    s.clearanceM = 2.0;
    std::vector<Iotd> clear;
    for (std::size_t i = 0; i < s.iotds.size(); ++i) {
      if (kind == 0 && i % 7 == 3) s.iotds[i].position = s.iotds[i / 2].position;  // duplicates
      bool outside = true;
      for (const NoFlyZone& z : s.noFlyZones) outside = outside && geometry::distanceToZone(s.iotds[i].position, z) > 3.0;
      if (outside) clear.push_back(s.iotds[i]);
    }
    s.iotds = clear;
    const ProblemData problem(s);
    const search::SearchData data(problem);
    for (int k : {1, 20, 40}) {
      const auto lists = search::nearestNeighbours(data, k);
      const std::size_t found = problem.flights()->keptPairs();
      EXPECT_EQ(lists, search::nearestNeighboursByScan(data, k)) << "kind " << kind << " k " << k;
      if (k == 1) {
        EXPECT_LT(3 * found, problem.flights()->keptPairs()) << "the lists found a third of the scan's distances or more";
      }
    }
  }
}

}  // namespace
}  // namespace autowpt

namespace autowpt {
namespace {

/// The least total energy of any plan, by brute force: for every subset of IoTDs the shortest
/// route through it (Held–Karp from the depot), kept if it fits storage and battery; then the
/// best partition into such routes.
double bruteForceOptimumJ(const ProblemData& p) {
  const std::size_t n = p.size();
  const std::size_t full = (std::size_t{1} << n) - 1;
  std::vector<std::vector<double>> path(full + 1, std::vector<double>(n, INFINITY));
  for (std::size_t i = 0; i < n; ++i) path[std::size_t{1} << i][i] = p.distanceToDepot(i);
  for (std::size_t mask = 1; mask <= full; ++mask)
    for (std::size_t last = 0; last < n; ++last) {
      if (!(mask >> last & 1) || path[mask][last] == INFINITY) continue;
      for (std::size_t next = 0; next < n; ++next)
        if (!(mask >> next & 1)) {
          double& to = path[mask | std::size_t{1} << next][next];
          to = std::min(to, path[mask][last] + p.distance(last, next));
        }
    }
  std::vector<double> route(full + 1, INFINITY);
  for (std::size_t mask = 1; mask <= full; ++mask) {
    double length = INFINITY, bits = 0.0, hover = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (mask >> i & 1) {
        length = std::min(length, path[mask][i] + p.distanceToDepot(i));
        bits += p.dataBits(i), hover += p.hoverEnergy(i);
      }
    const double energy = length * p.flightJoulesPerMetre() + hover;
    if (bits <= p.storageBits() && energy <= p.batteryJ()) route[mask] = energy;
  }
  std::vector<double> best(full + 1, INFINITY);
  best[0] = 0.0;
  for (std::size_t mask = 1; mask <= full; ++mask) {
    const std::size_t low = mask & (~mask + 1);  // the route of the lowest IoTD left
    for (std::size_t sub = mask; sub; sub = (sub - 1) & mask)
      if ((sub & low) && route[sub] < INFINITY) best[mask] = std::min(best[mask], route[sub] + best[mask ^ sub]);
  }
  return best[full];
}

/// A paper-preset scenario in a 300 m square with nLo … nLo + 3 IoTDs and storage drawn from
/// [storageLo, storageLo + storageSpan) MB: small enough for bruteForceOptimumJ.
Scenario tinyScenario(Rng& rng, std::size_t nLo, double storageLo, double storageSpan, std::uint64_t seed) {
  auto settings = generate::paperPreset();
  settings.n = nLo + rng.below(4);
  settings.region = {300.0, 300.0};
  settings.uav.storageMb = storageLo + rng.uniform(0.0, storageSpan);
  return generate::generateScenario(settings, seed);
}

/// The best of improver seeds 1 … 3 (300 perturbations each, every plan verified) is the
/// brute-force optimum: never below it, and found.
void expectBestOfThreeSeedsIsTheOptimum(const ProblemData& problem, const Plan& start, search::ImproveOptions options, int trial) {
  const double optimum = bruteForceOptimumJ(problem);
  double best = INFINITY;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    options.maxIterations = 300;
    options.seed = seed;
    const Plan plan = search::improvePlan(problem, start, options);
    EXPECT_TRUE(verifyPlan(problem.scenario(), plan).ok());
    best = std::min(best, energyOf(problem, plan));
  }
  EXPECT_GE(best, optimum * (1.0 - 1e-12)) << trial;
  EXPECT_LE(best, optimum * (1.0 + 1e-9)) << "trial " << trial << ": " << best << " J, the optimum " << optimum << " J";
}

TEST(ImproverOptions, LongRoutesTrySwapStarOnFewerRoutePairsAndShortRoutesMoveAmongFewerNeighbours) {
  auto planOf = [](std::vector<std::size_t> routeSizes) {
    Plan plan;
    std::size_t next = 0;
    for (std::size_t size : routeSizes) {
      Route route;
      for (std::size_t k = 0; k < size; ++k) route.iotds.push_back(next++);
      plan.routes.push_back(route);
    }
    return plan;
  };
  const search::ImproveOptions defaults;
  ASSERT_EQ(defaults.moves.swapStarNeighbours, 10);
  // The paper preset's long routes (an empty route does not shorten the mean): 3.
  EXPECT_EQ(search::optionsForStart(defaults, planOf({170, 150, 0})).moves.swapStarNeighbours, 3);
  // CVRP's short ones, and a mean of exactly the threshold: as asked.
  EXPECT_EQ(search::optionsForStart(defaults, planOf({12, 30, 8})).moves.swapStarNeighbours, 10);
  EXPECT_EQ(search::optionsForStart(defaults, planOf({50, 50})).moves.swapStarNeighbours, 10);
  EXPECT_EQ(search::optionsForStart(defaults, Plan{}).moves.swapStarNeighbours, 10);
  // Never more than asked for, and 0 turns the rule off.
  search::ImproveOptions fewer;
  fewer.moves.swapStarNeighbours = 2;
  EXPECT_EQ(search::optionsForStart(fewer, planOf({200})).moves.swapStarNeighbours, 2);
  search::ImproveOptions off;
  off.longRouteSwapStarNeighbours = 0;
  EXPECT_EQ(search::optionsForStart(off, planOf({200})).moves.swapStarNeighbours, 10);
  // Short routes (CVRP's) look at an IoTD's 15 nearest, up to a mean of 30 a route; long ones
  // and the paper preset's keep 20; never more than asked for, and 0 turns the rule off.
  ASSERT_EQ(defaults.neighbours, 20);
  EXPECT_EQ(search::optionsForStart(defaults, planOf({12, 30, 8})).neighbours, 15);
  EXPECT_EQ(search::optionsForStart(defaults, planOf({30, 30})).neighbours, 15);
  EXPECT_EQ(search::optionsForStart(defaults, planOf({31, 31, 0})).neighbours, 20);
  EXPECT_EQ(search::optionsForStart(defaults, planOf({170, 150})).neighbours, 20);
  EXPECT_EQ(search::optionsForStart(defaults, Plan{}).neighbours, 20);
  search::ImproveOptions narrow;
  narrow.neighbours = 8;
  EXPECT_EQ(search::optionsForStart(narrow, planOf({10})).neighbours, 8);
  search::ImproveOptions every;
  every.shortRouteNeighbours = 0;
  EXPECT_EQ(search::optionsForStart(every, planOf({10})).neighbours, 20);
  // The rest of the options pass through.
  search::ImproveOptions other;
  other.maxRemoved = 17;
  other.seed = 9;
  const search::ImproveOptions used = search::optionsForStart(other, planOf({100, 100}));
  EXPECT_EQ(used.maxRemoved, 17);
  EXPECT_EQ(used.seed, 9u);
}

TEST(ImproverRuins, StringRemovalFindsTheBruteForceOptimumOnTinyScenarios) {
  Rng rng(11);
  int tight = 0;
  for (int trial = 0; trial < 30; ++trial) {
    // 4 … 7 IoTDs, two or three a route.
    const Scenario scenario = tinyScenario(rng, 4, 1.5, 2.0, 5000 + static_cast<std::uint64_t>(trial));
    const ProblemData problem(scenario);  // holds a reference: the scenario must outlive it
    const Plan start = randomStart(problem, trial);
    search::ImproveOptions options;
    options.ruin = search::RuinKind::Strings;
    expectBestOfThreeSeedsIsTheOptimum(problem, start, options, trial);
    tight += evaluatePlan(problem, start).uavCount > 1;
  }
  EXPECT_GT(tight, 20);  // most have several routes, where strings matter
}

TEST(ImproverRuins, RouteEliminationFindsTheBruteForceOptimumOnNearlyFullTinyScenarios) {
  // 8 … 11 IoTDs, one to three a route, one UAV per IoTD to start, and half the perturbations
  // eliminations: nearly full routes, where the descent alone often stops above the optimum.
  Rng rng(13);
  int aboveAfterDescent = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Scenario scenario = tinyScenario(rng, 8, 1.6, 1.4, 7000 + static_cast<std::uint64_t>(trial));
    const ProblemData problem(scenario);
    Plan start;
    for (std::size_t i = 0; i < problem.size(); ++i) start.routes.push_back(Route{{i}});
    search::ImproveOptions options;
    options.penalisedDescent = false;
    aboveAfterDescent += energyOf(problem, search::improvePlan(problem, start, options)) > bruteForceOptimumJ(problem) * (1.0 + 1e-9);
    options.eliminationRate = 0.5;
    expectBestOfThreeSeedsIsTheOptimum(problem, start, options, trial);
  }
  EXPECT_GT(aboveAfterDescent, 5) << aboveAfterDescent;
}

TEST(ImproverRestarts, AStalledSearchRestartsFromTheEliteAndStillFindsTheBruteForceOptimum) {
  // 6 … 9 IoTDs, a stall limit of one perturbation per IoTD and acceptance by the outcomes'
  // spread: the search restarts often, and from accepted plans only, so the best of three
  // seeds is still the optimum and no plan is lost on the way back.
  Rng rng(17);
  std::size_t restarts = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const Scenario scenario = tinyScenario(rng, 6, 1.5, 2.0, 9000 + static_cast<std::uint64_t>(trial));
    const ProblemData problem(scenario);
    const Plan start = randomStart(problem, trial);
    search::ImproveOptions options;
    options.spreadThreshold = 1.0;
    options.restartAfter = 1.0;
    options.eliteSize = 3;
    expectBestOfThreeSeedsIsTheOptimum(problem, start, options, trial);
    search::ImproveStats stats;
    options.maxIterations = 300;
    search::improvePlan(problem, start, options, &stats);
    restarts += stats.restarts;
  }
  // 300 perturbations with a new best at most every few: dozens of restarts a trial.
  EXPECT_GT(restarts, 30u * 20u) << restarts;
}

}  // namespace
}  // namespace autowpt

namespace autowpt {
namespace {

TEST(ImproverThreads, OnlyATimedZoneFreeSearchOfEnoughIotdsRunsSideBySide) {
  search::ImproveOptions options;
  options.timeLimitSeconds = 10.0;
  EXPECT_EQ(search::parallelSearches(options, 1000, false), 1);  // one thread: one search
  options.threads = 2;
  EXPECT_EQ(search::parallelSearches(options, 1000, false), 2);
  EXPECT_EQ(search::parallelSearches(options, 1000, true), 1);  // round no-fly zones: one search
  EXPECT_EQ(search::parallelSearches(options, 99, false), 1);  // too few IoTDs to be worth it
  options.threads = 4;
  EXPECT_EQ(search::parallelSearches(options, 100, false), 4);
  search::ImproveOptions everyCore = options;
  everyCore.threads = 0;  // every core, as savings takes 0
  const int cores = coreCount();
  EXPECT_EQ(search::parallelSearches(everyCore, 1000, false), cores >= 2 ? cores : 1);
  search::ImproveOptions counted = options;
  counted.maxIterations = 5000;  // an iteration count stays one reproducible search
  EXPECT_EQ(search::parallelSearches(counted, 1000, false), 1);
  search::ImproveOptions shortLimit = options;
  shortLimit.timeLimitSeconds = 1.5;  // under two epochs
  EXPECT_EQ(search::parallelSearches(shortLimit, 1000, false), 1);
  search::ImproveOptions untimed = options;
  untimed.timeLimitSeconds = 0.0;  // to the first local optimum
  EXPECT_EQ(search::parallelSearches(untimed, 1000, false), 1);
  // Epochs: a quarter of the limit, never under a second.
  EXPECT_DOUBLE_EQ(search::epochLength(options), 2.5);
  options.timeLimitSeconds = 2.5;
  EXPECT_DOUBLE_EQ(search::epochLength(options), 1.0);
  EXPECT_EQ(search::parallelSearches(options, 1000, false), 4);
}

TEST(ImproverThreads, SearchesSideBySideGiveAVerifiedPlanNoWorseThanTheLocalOptimumAndStopOnRequest) {
  auto settings = generate::cvrpXPreset();
  settings.n = 500;
  generate::applyOverride(settings, "cvrp.route_size=20");
  for (std::uint64_t seed : {3u, 4u}) {
    const Scenario scenario = generate::generateScenario(settings, seed);
    const ProblemData problem(scenario);
    const Plan start = heuristics::solveClassical("savings", problem, {});
    search::ImproveOptions options;
    options.threads = 2;
    options.timeLimitSeconds = 0.6;
    options.epochSeconds = 0.15;
    search::ImproveStats stats;
    const Plan plan = search::improvePlan(problem, start, options, &stats);
    const Verification v = verifyPlan(scenario, plan);
    ASSERT_TRUE(v.ok()) << v.violations.front();
    EXPECT_EQ(stats.searches, 2u);
    EXPECT_GT(stats.iterations, 0u);
    EXPECT_LE(energyOf(problem, plan), stats.localOptimumEnergyJ + 1e-6);
    EXPECT_NEAR(energyOf(problem, plan), stats.finalEnergyJ, 1e-6 * stats.finalEnergyJ);
    std::size_t served = 0;
    for (const Route& route : plan.routes) served += route.iotds.size();
    EXPECT_EQ(served, problem.size());
    for (std::size_t k = 1; k < stats.trace.size(); ++k) EXPECT_LE(stats.trace[k].second, stats.trace[k - 1].second + 1e-9);

    // An iteration count keeps one search: the same plan at any thread count.
    search::ImproveOptions counted;
    counted.maxIterations = 150;
    counted.seed = seed;
    const Plan one = search::improvePlan(problem, start, counted);
    counted.threads = 2;
    EXPECT_EQ(search::improvePlan(problem, start, counted).routes, one.routes);

    // A stop request during the searches ends both; the best so far comes back, verified.
    std::atomic<bool> stop{false};
    options.stop = &stop;
    options.timeLimitSeconds = 600.0;
    options.epochSeconds = 100.0;
    std::jthread requester([&stop] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      stop = true;
    });
    search::ImproveStats stopped;
    const Plan early = search::improvePlan(problem, start, options, &stopped);
    EXPECT_TRUE(stopped.stopped);
    EXPECT_EQ(stopped.searches, 2u);
    EXPECT_TRUE(verifyPlan(scenario, early).ok());
    EXPECT_LE(energyOf(problem, early), stopped.localOptimumEnergyJ + 1e-6);
  }
}

}  // namespace
}  // namespace autowpt
