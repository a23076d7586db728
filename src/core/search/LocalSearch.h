#pragma once
// Local search over granular neighbourhoods (docs/planners.md): relocate of segments of 1–3 IoTDs
// (or-opt inside a route, relocate between routes, both orientations), swap of segments of 1–2
// IoTDs between routes, 2-opt inside a route and 2-opt* between routes. Every move is priced and checked against
// storage and battery in O(1) from the routes' prefix sums; only improving feasible moves are
// applied (first improvement). When no node move is left, SWAP* looks at pairs of routes that
// hold neighbouring IoTDs and exchanges one IoTD of each, each reinserted at its cheapest place
// in the other route (not necessarily where the other one was); this is what moves IoTDs
// between routes whose storage is full.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <algorithm>
#include <atomic>
#include <functional>
#include <limits>
#include <vector>

#include "search/SearchSolution.h"
#include "system/Random.h"

namespace autowpt::search {

enum class MoveKind { Relocate, Swap, TwoOpt, TwoOptStar, SwapStar };
const char* moveName(MoveKind kind);

struct LocalSearchOptions {
  bool relocate = true;    ///< includes or-opt inside a route
  bool swap = true;
  bool twoOpt = true;
  bool twoOptStar = true;
  bool swapStar = true;    ///< exchange two IoTDs of two routes, each to its best place (HGS's SWAP*)
  int swapStarNeighbours = 10;  ///< SWAP* tries routes that hold one of an IoTD's this many nearest
  int maxSegment = 3;      ///< relocate / or-opt segment lengths 1 … maxSegment
  int maxSwapSegment = 2;  ///< swap exchanges segments of 1 … maxSwapSegment IoTDs (1-1, 2-1, 2-2)
  bool betweenRoutes = true;  ///< false: only moves inside a route (a route-by-route polish)
  /// Round no-fly zones, above this many IoTDs SWAP* finds a route pair's distances only as it
  /// needs them (all of a pair cost path searches a search within a limit cannot afford: 56 s
  /// for 1 s of search at N = 7 345, and at N = 900 within 2.25 s plans 1–4 % worse); at or
  /// below, all at once (the same moves; faster once every distance is known: long runs).
  int lazySwapStarAbove = 0;
  /// SWAP* keeps each client's cheapest places in a route until the route changes (the same
  /// moves either way, a test; false recomputes them every time).
  bool cacheSwapStarPlaces = true;
  /// Penalised search (0 = strict, the default): routes may exceed storage or battery at a cost
  /// of this many J per excess bit and per excess J. Used to cross infeasible ground on the
  /// way to a better local optimum; the improver always ends strictly feasible.
  double storagePenaltyJPerBit = 0.0;
  double batteryPenalty = 0.0;
  bool operator==(const LocalSearchOptions&) const = default;
};

/// Called after every applied move (tests use it to check each step).
using MoveObserver = std::function<void(MoveKind, double energyBeforeJ, double energyAfterJ, const SearchSolution&)>;

class LocalSearch {
 public:
  /// `neighbours[c]`: the clients whose proximity to c is worth testing, nearest first.
  LocalSearch(const SearchData& data, std::vector<std::vector<int>> neighbours, LocalSearchOptions options = {});

  void setObserver(MoveObserver observer) { observer_ = std::move(observer); }
  /// A time budget: run() stops at this point even before a local optimum (the plan stays
  /// feasible: every applied move was). Without one, run() always descends to the optimum.
  void setDeadline(std::chrono::steady_clock::time_point deadline) { deadline_ = deadline; }
  /// A stop request (Ctrl-C): once *stop is true, run() stops as at a deadline. Null: none.
  void setStopFlag(const std::atomic<bool>* stop) { stop_ = stop; }
  /// Whether the last run() stopped at the deadline (or at a stop request).
  bool stoppedAtDeadline() const { return stoppedAtDeadline_; }
  /// Applies improving moves until none is left (a local optimum); returns how many it applied.
  /// Pairs whose routes are unchanged since they were last tested are skipped, so a run after a
  /// small change (a perturbation) only searches around it.
  std::size_t run(SearchSolution& solution, Rng& rng);
  /// The same descent from a local optimum that was changed a little (a ruin and recreate):
  /// only clients whose arcs changed (solution.takeTouched()) are searched, and each applied
  /// move adds the clients it touches. At N = 1000 this tests a few dozen clients where run()
  /// would test every client near a changed route. Ends at a local optimum of those moves.
  std::size_t runAroundChanges(SearchSolution& solution, Rng& rng);
  const std::vector<std::vector<int>>& neighbours() const { return neighbours_; }
  /// Node moves test only each client's `k` nearest neighbours (the improver's time-adaptive
  /// neighbourhood: small and fast early, all of them late); SWAP* and the lists are unchanged.
  void setNeighbourLimit(int k) { neighbourLimit_ = std::max(1, k); }
  /// The effort spent so far, machine-independent: move evaluations of node moves (about
  /// kMovesPerNeighbour per neighbour of each client searched) plus SWAP*'s distance-table cells.
  /// The improver shares its effort between perturbation kinds by it, so that the same seed and
  /// iteration count give the same plan on any machine.
  std::size_t work() const { return work_; }

  /// The three cheapest places to insert one client into a route: extra metres, insert after.
  struct TopInsertions {
    double cost[3] = {INFINITY, INFINITY, INFINITY};
    int after[3] = {-1, -1, -1};
    void add(double c, int position) {
      if (!(c < cost[2])) return;  // the common case, settled by one comparison
      insertAt(c < cost[0] ? 0 : c < cost[1] ? 1 : 2, c, position);
    }
    /// add() for positions offered in any order: ties go to the lower position, as when add()
    /// is offered them in order.
    void addInAnyOrder(double c, int position) {
      auto precedes = [&](int k) { return c < cost[k] || (c == cost[k] && (after[k] < 0 || position < after[k])); };
      if (precedes(0)) insertAt(0, c, position);
      else if (precedes(1)) insertAt(1, c, position);
      else if (precedes(2)) insertAt(2, c, position);
    }
    /// Spelled out: as loops GCC made the shifts calls to memmove (3–5 % of a search's time).
    void insertAt(int k, double c, int position) {
      if (k == 0) {
        cost[2] = cost[1], after[2] = after[1];
        cost[1] = cost[0], after[1] = after[0];
      } else if (k == 1) {
        cost[2] = cost[1], after[2] = after[1];
      }
      cost[k] = c;
      after[k] = position;
    }
  };

 private:
  /// Every node move between u and its neighbours (or, with `skipUnchanged`, those whose
  /// routes changed since u was last tested); whether any was applied.
  bool tryMovesOf(SearchSolution& s, int u, bool skipUnchanged);
  bool deadlinePassed();
  bool tryRelocate(SearchSolution& s, int u, int v);
  bool relocateSegment(SearchSolution& s, int ru, int pu, int length, int rv, int after);
  bool trySwap(SearchSolution& s, int u, int v);
  bool tryTwoOpt(SearchSolution& s, int u, int v);
  bool tryTwoOptStar(SearchSolution& s, int u, int v);
  /// Best SWAP* between routes ra and rb; applies it if it improves.
  bool trySwapStar(SearchSolution& s, int ra, int rb);
  template <bool lazy>
  bool trySwapStarOf(SearchSolution& s, int ra, int rb);  // lazy: round no-fly zones, reading distances as needed
  /// Round zones: in table_'s straight legs of routes a × b, what is known replaces them and the
  /// rest is negated (a lower bound, the sign bit saying unknown), counted a row and a column.
  void markUnknownDistances(const SearchRoute& a, const SearchRoute& b);
  /// SWAP* over route pairs changed since last tried; with `around`, only pairs that one of
  /// those clients links (the region a perturbation changed).
  bool swapStarPass(SearchSolution& s, const std::vector<int>* around = nullptr);
  bool improves(double deltaJ) const { return deltaJ < -minGainJ_; }
  bool strict() const { return options_.storagePenaltyJPerBit <= 0.0 && options_.batteryPenalty <= 0.0; }
  /// What the search minimises for one complete route: its energy, plus weighted excess in
  /// penalised mode; +infinity for an infeasible route in strict mode.
  double routeCost(double distanceM, double dataBits, double hoverJ) const;
  double routeCost(const Segment& route) const { return routeCost(route.distanceM, route.dataBits, route.hoverJ); }
  void report(MoveKind kind, double before, const SearchSolution& s);

  /// Gains below minGainJ_ are round-off, not improvement: accepting them lets a pair of
  /// moves undo each other for ever. Round-off grows with the energies summed, so the floor is
  /// relative: kRelativeMinGain of the one-UAV-per-IoTD plan's energy (an upper bound of any
  /// plan's), and never under kMinGainJ.
  static constexpr double kMinGainJ = 1e-7;
  static constexpr double kRelativeMinGain = 1e-12;
  double minGainJ_ = kMinGainJ;

  const SearchData& data_;
  std::vector<std::vector<int>> neighbours_;
  int neighbourLimit_ = std::numeric_limits<int>::max();
  LocalSearchOptions options_;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
  bool stoppedAtDeadline_ = false;
  const std::atomic<bool>* stop_ = nullptr;
  MoveObserver observer_;
  std::vector<long> lastTested_;
  std::vector<std::vector<long>> pairTested_;  ///< SWAP*: clock when a route pair was last tried
  std::size_t applied_ = 0;
  static constexpr std::size_t kMovesPerNeighbour = 16;
  std::size_t work_ = 0;
  /// SWAP*'s scratch: the distance table of a route pair, each client's three cheapest places
  /// in the other route, and per position the shortcut arc and the metres a removal saves.
  std::vector<double> table_, xs_, ys_;  ///< xs_, ys_: the second route's coordinates
  /// Round zones (lazy SWAP*): how many distances of each row and column of table_ are unknown.
  std::vector<int> unknownInRow_, unknownInColumn_;
  /// Each client's three cheapest places in the other route; round zones (lazy SWAP*), until a
  /// client is priced, its three places of least bound.
  std::vector<TopInsertions> intoA_, intoB_;
  std::vector<char> pricedB_, pricedA_;
  std::vector<double> shortcutA_, savingA_, shortcutB_, savingB_;
  /// The arc after each position of either route, and one client's places' prices.
  std::vector<double> edgeA_, edgeB_, placeSums_;
  std::vector<char> columnCached_;  ///< B's clients whose places in A came from the cache
  /// SWAP*: a client's three cheapest places in a route depend on that route's visits alone, so
  /// they are kept per route index and client with the route's contentKey() and read back while
  /// it matches: after a perturbation most pairs a pass tries have one route it left alone, and
  /// those places were half of SWAP*'s time. The same places as computing them (the same
  /// operations on the same visits). Round zones (lazy SWAP*) an unpriced client's least bounds
  /// are kept too: distances found since only raise bounds, so old ones still bound, and pricing
  /// finds the same three places from any bounds (price() in trySwapStarOf). Two routes with
  /// one digest (about 2⁻⁶⁴ a look-up) would mislead a move; the plan's verification stands behind it.
  struct CachedInsertions {
    std::uint64_t routeKey = 0;  ///< 0: nothing stored
    TopInsertions top;
    bool priced = true;  ///< false: top holds least bounds (lazy SWAP*)
  };
  /// Route r's row (one entry a node), or nullptr above the rows kMaxInsertionCacheBytes allow.
  CachedInsertions* insertionCacheOf(int r);
  static constexpr std::size_t kMaxInsertionCacheBytes = std::size_t{64} << 20;
  std::vector<std::vector<CachedInsertions>> insertionCache_;
};

}  // namespace autowpt::search
