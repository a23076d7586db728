#pragma once
// The local search's own mutable solution: routes as visit sequences with prefix sums of
// distance, data and hover energy, so that any segment is summarised in O(1). Converted from
// and to the immutable Plan with the constructor and toPlan() (PyVRP's load/unload).

#include <cstdint>
#include <vector>

#include "search/SearchData.h"
#include "system/Plan.h"

namespace autowpt::search {

class SearchRoute {
 public:
  /// Visits 0, clients…, 0.
  const std::vector<int>& visits() const { return visits_; }
  int numClients() const { return static_cast<int>(visits_.size()) - 2; }
  /// Position of the closing depot visit.
  int endPosition() const { return static_cast<int>(visits_.size()) - 1; }
  int at(int position) const { return visits_[static_cast<std::size_t>(position)]; }
  /// Summary of positions from … to (inclusive), from ≤ to.
  Segment segment(int from, int to) const {
    const auto f = static_cast<std::size_t>(from), t = static_cast<std::size_t>(to);
    return {visits_[f], visits_[t], cumDistance_[t] - cumDistance_[f], cumData_[t] - cumData_[f] + data_[f],
            cumHover_[t] - cumHover_[f] + hover_[f]};
  }
  Segment whole() const { return segment(0, endPosition()); }
  double distanceM() const { return cumDistance_.back(); }
  /// Clock value of the last change (for skipping unchanged neighbourhoods).
  long modifiedAt() const { return modifiedAt_; }
  /// A 64-bit digest of the visit sequence (never 0): what a cache of results that depend on
  /// the visits alone compares. Unlike modifiedAt it cannot mistake a route restored from an
  /// older plan, or one made in a copy of the solution, for the one it saw.
  std::uint64_t contentKey() const { return contentKey_; }

 private:
  friend class SearchSolution;
  void assign(const SearchData& data, std::vector<int> visits, long clock);

  std::vector<int> visits_{0, 0};
  std::vector<double> cumDistance_{0.0, 0.0};  ///< distance from the start to each position
  std::vector<double> cumData_{0.0, 0.0};      ///< data of positions 0…p
  std::vector<double> cumHover_{0.0, 0.0};
  std::vector<double> data_{0.0, 0.0};         ///< data of position p alone
  std::vector<double> hover_{0.0, 0.0};
  long modifiedAt_ = 0;
  std::uint64_t contentKey_ = 1;
};

class SearchSolution {
 public:
  SearchSolution(const SearchData& data, const Plan& plan);

  /// The plan without empty routes.
  Plan toPlan() const;
  /// Total energy, J: flight of every route plus all hover energy.
  double energyJ() const;

  int numRoutes() const { return static_cast<int>(routes_.size()); }
  const SearchRoute& route(int r) const { return routes_[static_cast<std::size_t>(r)]; }
  int routeOf(int client) const { return routeOf_[static_cast<std::size_t>(client)]; }
  int positionOf(int client) const { return positionOf_[static_cast<std::size_t>(client)]; }
  long clock() const { return clock_; }
  const SearchData& data() const { return *data_; }

  /// Replaces route r's visits (0, clients…, 0) and updates every index.
  void setRoute(int r, std::vector<int> visits);
  /// Appends a route serving `clients` (may be empty) and returns its index.
  int addRoute(const std::vector<int>& clients);
  /// Removes `clients` from their routes.
  void removeClients(const std::vector<int>& clients);
  /// Becomes a copy of `other` while keeping the clock moving forward: routes changed after
  /// this get stamps newer than anything a local search has seen. Routes restored unchanged
  /// keep their old stamps, which is right when `other` is a local optimum (the search may
  /// skip pairs between them).
  void restore(const SearchSolution& other);
  /// Removes routes without clients. Routes that move to another index are stamped anew, so a
  /// local search's per-route-pair memory never mistakes one for the route that was there.
  void dropEmptyRoutes();
  /// Marks a client as unrouted (after removeClients) — routeOf is −1.
  bool isRouted(int client) const { return routeOf(client) >= 0; }

  /// Clients whose arcs (the pair of visits beside them, either way round) changed since the
  /// last takeTouched(), each once: where a local search after a small change needs to look.
  std::vector<int> takeTouched();
  /// Marks every client of route r as touched, so that the next runAroundChanges searches
  /// around the whole route (a route a penalised search left overfull or changed).
  void touchRoute(int r);

 private:
  const SearchData* data_;
  std::vector<SearchRoute> routes_;
  std::vector<int> routeOf_;
  std::vector<int> positionOf_;
  std::vector<int> predecessor_, successor_;  ///< per client; 0 is the depot, −1 unrouted
  std::vector<int> touched_;
  std::vector<char> isTouched_;
  long clock_ = 0;
};

/// Visits of route `r` with positions [from, to] replaced by `insert` (helper for moves).
std::vector<int> spliceVisits(const SearchRoute& route, int from, int to, const std::vector<int>& insert);

}  // namespace autowpt::search
