#pragma once
// `--improve`: local search to a local optimum (strict, then once through penalised infeasible
// plans and back), then — while time (or an iteration budget) remains — ruin and recreate:
// remove a few related IoTDs, reinsert each greedily at its cheapest feasible place, search
// locally again, and accept by a decaying threshold (optionally one that follows the spread of
// the outcomes, and restarts from an elite of accepted plans when the search stalls). With
// threads and a time limit, several such searches run side by side in epochs, each epoch from
// the best plan of the last.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "search/LocalSearch.h"
#include "system/Plan.h"

namespace autowpt::search {

/// How a perturbation ruins the plan before recreating it.
enum class RuinKind {
  Related,  ///< a random IoTD and its nearest routed neighbours
  Strings,  ///< strings (runs of consecutive stops) around a random IoTD, one per nearby route (SISR)
  Mixed,    ///< one or the other, at random
};

struct ImproveOptions {
  /// Wall-clock budget for the whole improvement; 0 stops at the first local optimum.
  double timeLimitSeconds = 0.0;
  /// Perturbation iterations at most; with no time limit this makes the result independent of
  /// the machine's speed (same seed, same plan).
  std::size_t maxIterations = std::numeric_limits<std::size_t>::max();
  std::uint64_t seed = 1;
  // Defaults chosen on bench_cvrplib's generated tuning scenarios (--tuning 1000: CVRP-like,
  // 23 IoTDs a route; --tuning-paper 500: the paper preset, 170 a route), never on the X
  // instances or the bench files it reports.
  int neighbours = 20;            ///< granular neighbourhood size k
  /// > 0: node moves start with this many neighbours and reach `neighbours` at the end of the
  /// budget (time-adaptive: cheap descents early, the full neighbourhood late); 0: always k.
  int neighboursEarly = 0;
  /// IoTDs removed per perturbation, drawn from [minRemoved, maxRemoved]; 0 = from the plan:
  /// maxRemoved about half a mean route, from 12 to 25, and minRemoved a fifth of it, at least
  /// 3. Short routes (CVRP-like) want small ruins, the paper's long ones larger.
  int minRemoved = 0;
  int maxRemoved = 0;
  /// Strings take whole runs of a route, so short routes (CVRP's 5–10 stops) are broken up and
  /// rebuilt rather than losing a stop here and there. On the tuning set none of the three
  /// is significantly better (bench/anytime-tuning/README.md), so related stays.
  RuinKind ruin = RuinKind::Related;
  /// Share of the perturbations that try to fly one UAV fewer (route elimination: the lighter
  /// of two routes emptied into the others through penalised descents); what nearly full routes
  /// need, where a ruin and strict recreate cannot empty a route.
  double eliminationRate = 0.1;
  /// The most of the search's effort (LocalSearch::work) eliminations may take.
  double eliminationEffort = 0.2;
  /// Acceptance threshold, a fraction of the energy, falling as the square of the budget left.
  double initialThreshold = 0.001;
  /// > 0: the threshold follows the spread of the perturbations' outcomes instead: this many
  /// times the median |energy change| of the last 256 candidates that changed the energy,
  /// falling as the square of the budget left. A fraction of the energy is too loose where
  /// one move changes little (long routes) and too tight where it changes much (short ones);
  /// the spread is what the instance's own moves gain and lose. 0: the fraction above.
  double spreadThreshold = 0.0;
  /// > 0: when this many × N perturbations in a row found no new best, the search restarts
  /// from one of the best distinct plans it has accepted (an elite of `eliteSize`, drawn at
  /// random), so that a search stuck in one valley (every seed ending on the same plan) moves
  /// on. 0: no restarts.
  double restartAfter = 0.0;
  int eliteSize = 4;
  LocalSearchOptions moves;
  /// Where the start's routes hold more than longRouteClients IoTDs on average (the paper
  /// preset's 80–170; CVRP's 5–40), SWAP* tries only route pairs that hold one of an IoTD's
  /// this many nearest (at most moves.swapStarNeighbours; 0: as moves says). A pair of such
  /// routes costs |a|·|b| ≈ 20 000 insertions, so fewer pairs buy more perturbations: on
  /// tuning fields (paper preset, seeds 300–311 at N ≈ 900 and 700–709 at 500 and 2 000) the
  /// default limit's gap to a 60 s run fell from 1.86 to 1.29 % without zones and from 2.3 to
  /// 1.86 % with 30 zones, −0.67 % energy at N = 2 000, none at 500 (three routes: every pair
  /// neighbours anyway); CVRP-like fields (x800) within ±0.1 %.
  int longRouteSwapStarNeighbours = 3;
  double longRouteClients = 50.0;
  /// Where the start's routes hold at most shortRouteClients IoTDs on average (CVRP's 5–40),
  /// node moves look at an IoTD's this many nearest, not `neighbours` (at most that; 0: as
  /// `neighbours` says): cheaper descents, more perturbations. On CVRP-like tuning fields at
  /// N = 1 000, 8 s, 18 runs each: cvrp-x with 23 a route −0.11 ± 0.21 % distance (t −2.2;
  /// 10 and 12 alike, 30 +0.08 %), the paper field with 23 a route −0.06 ± 0.18 %; on the
  /// paper preset's long routes no gain (+0.01 / +0.10 / +0.06 % at N = 500 / 1 000 / 2 000),
  /// so they keep `neighbours`.
  int shortRouteNeighbours = 15;
  double shortRouteClients = 30.0;
  /// A stop request (Ctrl-C, SIGTERM): once *stop is true the search ends as at its deadline and
  /// returns the best plan so far. Null: none.
  const std::atomic<bool>* stop = nullptr;
  /// After the first strict local optimum, descend once more through penalised (possibly
  /// infeasible) plans, repair with rising penalties, descend strictly again; keep the better.
  bool penalisedDescent = true;
  /// With a time limit, the penalised descent may take at most this share of it (it ends at
  /// that deadline and its plan is kept only when feasible and better): at N = 10 000 it would
  /// take about 5 s and gain nothing, so a 5 s budget spent 3.9 s there and none on the
  /// perturbations that do gain. A count of iterations bounds nothing here.
  double penalisedShare = 0.25;
  /// Search threads. With two or more, a time limit of at least two shortest epochs (no
  /// iteration count: that stays one reproducible search), fewestClientsSideBySide IoTDs and no
  /// no-fly zones, the perturbations after the first local optimum run in epochs of
  /// max(epochSeconds, epochShare × the limit): each thread searches the whole plan from the
  /// epoch's start with a seed of its own, and the next epoch starts from the best of them.
  /// Two threads against one on tuning fields (bench/cvrp-tuning/README.md): CVRP-like of
  /// X-n1001-k43's class at N = 1000 and 8 s, epochs of 1 / 2 / 4 s: −0.14 / −0.25 / −0.18 ±
  /// 0.05 % distance (twice the time on one thread: −0.22 %); the paper preset at auto's default
  /// limits, 1 s epochs: −0.21 ± 0.11 % energy at N = 1000 (2.5 s; with 0.625 s epochs +0.11:
  /// each epoch's fresh searches cost), −0.21 ± 0.31 % at 2000 and −0.29 ± 0.14 % at 10 000 (5 s;
  /// 1.25 s epochs −0.33); CVRP-like of X-n101-k25's class at N = 100 and 10 s −0.12 ± 0.08 %.
  /// Cutting the plan into sectors round the depot, one a thread, gave −0.11 % on the first and
  /// was dropped.
  int threads = 1;  ///< 0: every core (as solveSavings' threads)
  double epochSeconds = 1.0;
  double epochShare = 0.25;
  int fewestClientsSideBySide = 100;
};

struct ImproveStats {
  double initialEnergyJ = 0.0;
  double localOptimumEnergyJ = 0.0;
  double finalEnergyJ = 0.0;
  double secondsToLocalOptimum = 0.0;
  double seconds = 0.0;
  std::size_t iterations = 0;
  std::size_t movesToLocalOptimum = 0;
  std::size_t restarts = 0;  ///< stalls after which the search went back to an elite plan
  bool stopped = false;      ///< the search ended at a stop request, before its budget
  std::size_t peakRoutes = 0;  ///< the most routes (empty ones included) a working plan held
  std::size_t searches = 1;    ///< searches side by side (ImproveOptions::threads); 1: one
  /// The best energy so far against the seconds since the start: the start, the first local
  /// optimum, then every new best (an anytime curve: gap at t, primal integral).
  std::vector<std::pair<double, double>> trace;
};

/// Improves a feasible plan; the result is feasible and never worse. Empty routes disappear.
/// Routes that start or end at the depot's own position join another route for free (the arc
/// between them runs through the depot): every move of the search gains nothing there, so
/// without this a field of IoTDs on the depot keeps one UAV per IoTD. Each such route is
/// appended or prepended to the first route it fits (storage and battery), energy unchanged.
Plan joinRoutesAtTheDepot(const ProblemData& problem, Plan plan);

/// The options improvePlan searches `start` with: above longRouteClients IoTDs a route (the
/// mean over its non-empty routes) SWAP* tries fewer route pairs (longRouteSwapStarNeighbours).
ImproveOptions optionsForStart(const ImproveOptions& requested, const Plan& start);

/// The epoch of searches side by side: max(epochSeconds, epochShare × timeLimitSeconds).
double epochLength(const ImproveOptions& options);

/// How many searches improvePlan runs side by side for `clients` IoTDs (1: one; see
/// ImproveOptions::threads).
int parallelSearches(const ImproveOptions& options, int clients, bool roundZones);

Plan improvePlan(const ProblemData& problem, const Plan& start, const ImproveOptions& options,
                 ImproveStats* stats = nullptr);

}  // namespace autowpt::search
