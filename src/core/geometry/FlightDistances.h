#pragma once
// Every flown distance between a scenario's stops round its no-fly zones (issue 48), found when a
// planner first asks for it and then kept. Planners read a few hundred pairs a stop (neighbours,
// the routes' own legs), not all N²: at N = 10 000 with 100 zones the whole table took 20 s,
// the pairs `auto` reads well under one (bench_zoned_planning, docs/benchmarks.md). The distances
// from the first stop (the depot) are found at once, in one search; the decoders' masks, which
// read whole rows, ask for every pair at once (prepareEveryPair).
//
// Thread-safe: savings' threads ask at once. The kept pairs are an open-addressing table whose
// slots are claimed by compare-and-swap; a pair two threads find together is the same number
// (a pure function of its two stops), so which one keeps it does not matter.

#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "geometry/ClearPaths.h"

namespace autowpt::geometry {

class FlightDistances {
 public:
  /// Slots for this many pairs a stop (or more, rounded up to a power of two), at most half
  /// full: `auto` at N = 7 345 with 100 zones keeps about 90 a stop, savings about 110
  /// (bench_zoned_planning); a pair beyond a full store is found again each time it is asked.
  static constexpr std::size_t kPairsPerStop = 128;
  /// Where found pairs are kept: a square grid, a slot for every pair (8 bytes a pair, one load
  /// to read: the local search reads a distance for every move it prices), automatically up to
  /// kGridUpTo stops (32 MB); beyond, the hashed store of pairsPerStop pairs a stop.
  enum class Store { Automatic, Grid, Hashed };
  static constexpr std::size_t kGridUpTo = 2048;

  /// `stops` clear of every zone and reachable from the first (validateScenario's checks).
  FlightDistances(std::shared_ptr<const ClearPaths> paths, std::vector<Point> stops, Store store = Store::Automatic,
                  std::size_t pairsPerStop = kPairsPerStop);
  ~FlightDistances();
  FlightDistances(const FlightDistances&) = delete;
  FlightDistances& operator=(const FlightDistances&) = delete;

  std::size_t size() const { return stops_.size(); }
  const std::vector<Point>& stops() const { return stops_; }
  const ClearPaths& paths() const { return *paths_; }

  /// The length of the shortest clear path between stops a and b (symmetric, 0 when a = b).
  double distance(std::size_t a, std::size_t b) const {
    const double metres = known(a, b);
    if (!std::isnan(metres)) return metres;
    return grid_ ? intoGrid(a, b) : a < b ? kept(a, b) : kept(b, a);
  }
  /// distance(a, b) when it is already known, else NaN (nothing is searched): for those who can
  /// settle a question with a lower bound where a distance is not known yet.
  double known(std::size_t a, std::size_t b) const {
    if (a == b) return 0.0;
    if (a == 0) return fromFirst_[b];
    if (b == 0) return fromFirst_[a];
    if (grid_) {
      const std::uint64_t bits = grid_[a * stops_.size() + b].load(std::memory_order_relaxed);
      return bits != 0 ? decoded(bits) : std::numeric_limits<double>::quiet_NaN();
    }
    if (everyPairReady_.load(std::memory_order_acquire)) return everyPair_[a * stops_.size() + b];
    return a < b ? keptOnly(a, b) : keptOnly(b, a);
  }
  /// What is known of a pair without a search, a byte a pair (the grid store; a row of them is
  /// an eighth of the grid's): nothing yet; that the leg is straight, so the
  /// distance is std::sqrt of the squared distance, which a reader computes for itself (several
  /// at a time); or that known() holds it (a detour, the first stop's row, a = b). The hashed
  /// store answers Unknown or Known. SWAP* reads this for every pair of two routes.
  enum class Leg : std::uint8_t { Unknown = 0, Straight = 1, Known = 2 };
  Leg leg(std::size_t a, std::size_t b) const {
    if (a == 0 || b == 0 || a == b) return Leg::Known;
    if (!legs_) return std::isnan(known(a, b)) ? Leg::Unknown : Leg::Known;
    return legs_[a * stops_.size() + b].load(std::memory_order_acquire);
  }
  /// For stop a and stops to[0..count): distances[k] holds the straight distance from a to
  /// to[k] on entry and, on return, the flown one where it is known, else the straight one
  /// negated (a lower bound; the sign bit says unknown; nothing is searched). Reads leg() a
  /// row at a time: the local search asks this for every pair of two routes.
  void knownOrNegated(std::size_t a, const int* to, std::size_t count, double* distances) const;
  /// From the first stop to each (its own entry 0).
  const std::vector<double>& fromFirst() const { return fromFirst_; }

  /// Finds every pair now, one search a stop (ClearPaths::distanceTable): for those who read
  /// whole rows. Afterwards distance() reads that table (the grid: the pairs not yet found).
  /// Once; thread-safe.
  void prepareEveryPair() const;
  /// How many pairs are kept so far (not counting the first stop's row).
  std::size_t keptPairs() const { return used_.load(std::memory_order_relaxed); }

 private:
  /// A distance is kept as its bits with the sign bit set (never negative, so 0 means unknown).
  static constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
  static std::uint64_t encoded(double metres) { return std::bit_cast<std::uint64_t>(metres) | kSign; }
  static double decoded(std::uint64_t bits) { return std::bit_cast<double>(bits & ~kSign); }
  double intoGrid(std::size_t a, std::size_t b) const;  // found and written to both halves
  double kept(std::size_t a, std::size_t b) const;  // a < b, the hashed store
  double keptOnly(std::size_t a, std::size_t b) const;  // a < b: the hashed store's, or NaN
  double find(std::size_t a, std::size_t b) const;  // from scratch
  /// Stop s's memo of its legs to the candidates (made when first needed), or null once the
  /// memos hold kMemoBytes.
  ClearPaths::LegMemo* memoOf(std::size_t stop) const;
  static constexpr std::size_t kMemoBytes = std::size_t{256} << 20;

  std::shared_ptr<const ClearPaths> paths_;
  std::vector<Point> stops_;
  std::vector<double> fromFirst_;

  std::unique_ptr<std::atomic<std::uint64_t>[]> grid_;  ///< size² slots (Store::Grid), else null
  /// leg() of every pair, size² (Store::Grid), else null; set (released) after the grid's slot,
  /// so that a reader of Known finds the distance there.
  std::unique_ptr<std::atomic<Leg>[]> legs_;
  void noteLeg(std::size_t a, std::size_t b, double metres) const;  // both halves
  /// Keeps `metres` for lo < hi unless the pair is kept already (its first writer counts it),
  /// writes what (lo, hi) holds to the mirror slot and the legs; returns what is kept.
  double keepInGrid(std::size_t lo, std::size_t hi, double metres) const;
  /// A hashed slot: key 0 empty, else a · size + b + 1; bits 0 not yet written, else encoded().
  struct Slot {
    std::atomic<std::uint64_t> key{0};
    std::atomic<std::uint64_t> bits{0};
  };
  std::unique_ptr<Slot[]> slots_;
  std::size_t mask_ = 0;
  int shift_ = 64;  ///< a key's hash is its top bits: 64 − log2(slots)
  /// Where a key's probe starts: Fibonacci hashing spreads neighbouring keys.
  std::size_t firstSlot(std::uint64_t key) const { return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_); }
  mutable std::atomic<std::size_t> used_{0};

  std::unique_ptr<std::atomic<ClearPaths::LegMemo*>[]> memos_;
  mutable std::atomic<std::size_t> memoBytes_{0};

  mutable std::once_flag everyPairOnce_;
  mutable std::atomic<bool> everyPairReady_{false};
  mutable std::vector<double> everyPair_;
};

}  // namespace autowpt::geometry
