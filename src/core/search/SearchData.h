#pragma once
// The flat arrays the local search works on. Node 0 is the depot and node i + 1 is IoTD i of
// the scenario (PyVRP's convention), so a route is a visit sequence 0, c1, …, ck, 0.

#include <cmath>
#include <vector>

#include "geometry/FlightDistances.h"
#include "system/ProblemData.h"

namespace autowpt::search {

/// A run of consecutive visits, summarised for O(1) concatenation (segments that
/// merge). Reversing a segment keeps its length because distances are symmetric.
struct Segment {
  int first = 0;
  int last = 0;
  double distanceM = 0.0;  ///< along the segment, from first to last
  double dataBits = 0.0;
  double hoverJ = 0.0;
  Segment reversed() const { return {last, first, distanceM, dataBits, hoverJ}; }
};

class SearchData {
 public:
  explicit SearchData(const ProblemData& problem);

  int numClients() const { return static_cast<int>(x_.size()) - 1; }
  /// Positions: for drawing, grids and Euclidean lower bounds; a distance is distance()'s.
  double x(int node) const { return x_[node]; }
  double y(int node) const { return y_[node]; }
  bool roundedDistances() const { return rounded_; }
  /// Whether distances are flown round no-fly zones (ProblemData::flights) rather than straight.
  bool flownRoundZones() const { return flights_ != nullptr; }
  double distance(int a, int b) const {
    // Round no-fly zones every flown distance is ProblemData's (same node order).
    if (flights_) return flights_->distance(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
    return straightDistance(a, b);
  }
  /// distance(a, b) where it is known, else the straight distance below it (round no-fly zones
  /// a bound that needs no path search); without zones distance(a, b) itself.
  double atLeast(int a, int b) const {
    if (flights_) {
      const double metres = flights_->known(static_cast<std::size_t>(a), static_cast<std::size_t>(b));
      if (!std::isnan(metres)) return metres;
    }
    return straightDistance(a, b);
  }
  /// The straight line, rounded where the scenario's distances are: without zones distance()
  /// itself; round them (never rounded: validation refuses both) a bound of the flown one.
  double straightDistance(int a, int b) const {
    const double dx = x_[a] - x_[b], dy = y_[a] - y_[b];
    const double d = std::sqrt(dx * dx + dy * dy);
    return rounded_ ? std::floor(d + 0.5) : d;
  }
  /// Round no-fly zones, from a to each of to[0..count): straight distances in, on return the
  /// flown ones where known, else negated (FlightDistances::knownOrNegated; no search).
  void knownOrNegated(int a, const int* to, int count, double* distances) const {
    flights_->knownOrNegated(static_cast<std::size_t>(a), to, static_cast<std::size_t>(count), distances);
  }
  double dataBits(int node) const { return data_[node]; }
  double hoverJ(int node) const { return hover_[node]; }
  double flightJoulesPerMetre() const { return flightJPerM_; }
  double batteryJ() const { return batteryJ_; }
  double storageBits() const { return storageBits_; }

  Segment single(int node) const { return {node, node, 0.0, data_[node], hover_[node]}; }
  Segment merge(const Segment& a, const Segment& b) const {
    return {a.first, b.last, a.distanceM + distance(a.last, b.first) + b.distanceM, a.dataBits + b.dataBits,
            a.hoverJ + b.hoverJ};
  }
  template <typename... Rest>
  Segment merge(const Segment& a, const Segment& b, const Rest&... rest) const {
    return merge(merge(a, b), rest...);
  }
  /// Energy of a complete route (a segment from depot to depot): P^F·L/v + Σ e_i.
  double energyJ(const Segment& route) const { return flightJPerM_ * route.distanceM + route.hoverJ; }
  /// Both constraints of docs/system-model.md.
  bool fits(const Segment& route) const {
    return route.dataBits <= storageBits_ && energyJ(route) <= batteryJ_;
  }

 private:
  std::vector<double> x_, y_, data_, hover_;
  const geometry::FlightDistances* flights_ = nullptr;  ///< ProblemData::flights(), when there are zones
  double flightJPerM_;
  double batteryJ_;
  double storageBits_;
  bool rounded_;
};

/// Each client's k nearest other clients, nearest first, ties to the lower node (the granular
/// neighbourhood). Above a few hundred clients a grid of about two clients per cell is searched
/// ring by ring, so the lists cost about O(N·k log k) instead of O(N²); the same lists as
/// nearestNeighboursByScan (a test).
std::vector<std::vector<int>> nearestNeighbours(const SearchData& data, int k);
/// The same by scanning every pair.
std::vector<std::vector<int>> nearestNeighboursByScan(const SearchData& data, int k);

}  // namespace autowpt::search
