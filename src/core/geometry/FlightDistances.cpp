#include "geometry/FlightDistances.h"

#include <bit>
#include <cmath>
#include <limits>

namespace autowpt::geometry {

FlightDistances::FlightDistances(std::shared_ptr<const ClearPaths> paths, std::vector<Point> stops, Store store, std::size_t pairsPerStop)
    : paths_(std::move(paths)), stops_(std::move(stops)) {
  const std::size_t n = stops_.size();
  fromFirst_.assign(n, 0.0);
  if (n > 1) {
    const std::vector<Point> rest(stops_.begin() + 1, stops_.end());
    const std::vector<double> row = paths_->distancesFrom(stops_[0], rest);
    std::copy(row.begin(), row.end(), fromFirst_.begin() + 1);
  }
  memos_ = std::make_unique<std::atomic<ClearPaths::LegMemo*>[]>(n);
  for (std::size_t s = 0; s < n; ++s) memos_[s].store(nullptr, std::memory_order_relaxed);
  if (store == Store::Grid || (store == Store::Automatic && n <= kGridUpTo)) {
    grid_ = std::make_unique<std::atomic<std::uint64_t>[]>(n * n);  // every slot 0: unknown
    legs_ = std::make_unique<std::atomic<Leg>[]>(n * n);             // every pair Unknown
    // The first stop's column and the diagonal, Known in the grid too, so that a reader of a
    // row (knownOrNegated) needs no case of its own for them.
    for (std::size_t s = 1; s < n; ++s) {
      grid_[s * n].store(encoded(fromFirst_[s]), std::memory_order_relaxed);
      grid_[s * n + s].store(encoded(0.0), std::memory_order_relaxed);
      legs_[s * n].store(Leg::Known, std::memory_order_relaxed);
      legs_[s * n + s].store(Leg::Known, std::memory_order_relaxed);
    }
    return;
  }
  const std::size_t pairs = n < 2 ? 0 : std::min(n * (n - 1) / 2, n * pairsPerStop);
  const std::size_t slots = std::bit_ceil(std::max<std::size_t>(64, 2 * pairs));
  slots_ = std::make_unique<Slot[]>(slots);
  mask_ = slots - 1;
  shift_ = 64 - std::countr_zero(slots);
}

FlightDistances::~FlightDistances() {
  for (std::size_t s = 0; s < stops_.size(); ++s) delete[] memos_[s].load();
}

ClearPaths::LegMemo* FlightDistances::memoOf(std::size_t stop) const {
  ClearPaths::LegMemo* memo = memos_[stop].load(std::memory_order_acquire);
  if (memo) return memo;
  const std::size_t bytes = paths_->candidates().size() * sizeof(ClearPaths::LegMemo);
  if (memoBytes_.fetch_add(bytes, std::memory_order_relaxed) + bytes > kMemoBytes) {
    memoBytes_.fetch_sub(bytes, std::memory_order_relaxed);
    return nullptr;
  }
  auto* fresh = new ClearPaths::LegMemo[paths_->candidates().size()]();  // every entry unknown
  if (memos_[stop].compare_exchange_strong(memo, fresh, std::memory_order_acq_rel)) return fresh;
  delete[] fresh;  // another thread made it first
  memoBytes_.fetch_sub(bytes, std::memory_order_relaxed);
  return memo;
}

double FlightDistances::find(std::size_t a, std::size_t b) const {
  // Clear legs are the common case and need no memo; a detour's search reads both ends'.
  const Point from = stops_[a], to = stops_[b];
  if (paths_->legClearBetweenClear(from, to)) return std::sqrt(squaredDistance(from, to));
  return paths_->detourLength(from, to, memoOf(a), memoOf(b));
}

double FlightDistances::intoGrid(std::size_t a, std::size_t b) const {
  // Found from the lower stop, as the hashed store does.
  const std::size_t lo = std::min(a, b), hi = std::max(a, b);
  return keepInGrid(lo, hi, find(lo, hi));
}

double FlightDistances::keepInGrid(std::size_t lo, std::size_t hi, double metres) const {
  // Written to (lo, hi) first: the first writer counts it, and the mirror slot gets what (lo, hi)
  // holds, so that both halves agree.
  const std::size_t n = stops_.size();
  const std::uint64_t mine = encoded(metres);
  std::uint64_t kept = 0;  // what (lo, hi) holds: ours, or what another thread wrote first
  if (grid_[lo * n + hi].compare_exchange_strong(kept, mine, std::memory_order_relaxed)) {
    used_.fetch_add(1, std::memory_order_relaxed);
    kept = mine;
  }
  grid_[hi * n + lo].store(kept, std::memory_order_relaxed);
  noteLeg(lo, hi, decoded(kept));
  return decoded(kept);
}

void FlightDistances::knownOrNegated(std::size_t a, const int* to, std::size_t count, double* distances) const {
  if (a == 0 || !legs_) {
    for (std::size_t k = 0; k < count; ++k) {
      const double metres = known(a, static_cast<std::size_t>(to[k]));
      distances[k] = std::isnan(metres) ? -distances[k] : metres;
    }
    return;
  }
  const std::atomic<Leg>* legs = &legs_[a * stops_.size()];
  const std::atomic<std::uint64_t>* grid = &grid_[a * stops_.size()];
  for (std::size_t k = 0; k < count; ++k) {
    const auto b = static_cast<std::size_t>(to[k]);
    const Leg leg = legs[b].load(std::memory_order_relaxed);
    if (leg == Leg::Unknown) {  // the common case, in the local search most of a row
      distances[k] = -distances[k];
    } else if (leg == Leg::Known) {
      std::atomic_thread_fence(std::memory_order_acquire);  // Known was released after the grid's slot
      distances[k] = decoded(grid[b].load(std::memory_order_relaxed));
    }
  }
}

void FlightDistances::noteLeg(std::size_t a, std::size_t b, double metres) const {
  // Straight when the distance is the straight one to the bit (a detour is longer; one of equal
  // length reads the same either way).
  const Leg leg = metres == std::sqrt(squaredDistance(stops_[a], stops_[b])) ? Leg::Straight : Leg::Known;
  legs_[a * stops_.size() + b].store(leg, std::memory_order_release);
  legs_[b * stops_.size() + a].store(leg, std::memory_order_release);
}

double FlightDistances::kept(std::size_t a, std::size_t b) const {
  const std::uint64_t key = static_cast<std::uint64_t>(a) * stops_.size() + b + 1;
  // Linear probing from the key's first slot. Every thread probes a key's slots in the same
  // order and a slot once claimed stays so, so a pair is kept once.
  std::size_t slot = firstSlot(key);
  double metres = 0.0;
  bool found = false;
  for (std::size_t probe = 0; probe <= mask_; ++probe, slot = (slot + 1) & mask_) {
    Slot& s = slots_[slot];
    std::uint64_t seen = s.key.load(std::memory_order_acquire);
    if (seen == 0) {
      if (!found) metres = find(a, b), found = true;
      if (used_.load(std::memory_order_relaxed) * 2 > mask_) return metres;  // half full: keep no more
      if (s.key.compare_exchange_strong(seen, key, std::memory_order_acq_rel)) {
        s.bits.store(encoded(metres), std::memory_order_release);
        used_.fetch_add(1, std::memory_order_relaxed);
        return metres;
      }
      // Another thread claimed the slot meanwhile (`seen` is now its key).
    }
    if (seen == key) {
      const std::uint64_t bits = s.bits.load(std::memory_order_acquire);
      if (bits != 0) return decoded(bits);
      return found ? metres : find(a, b);  // still being written: find it too
    }
  }
  return found ? metres : find(a, b);
}

double FlightDistances::keptOnly(std::size_t a, std::size_t b) const {
  const std::uint64_t key = static_cast<std::uint64_t>(a) * stops_.size() + b + 1;
  std::size_t slot = firstSlot(key);
  for (std::size_t probe = 0; probe <= mask_; ++probe, slot = (slot + 1) & mask_) {
    const std::uint64_t seen = slots_[slot].key.load(std::memory_order_acquire);
    if (seen == 0) break;
    if (seen == key) {
      const std::uint64_t bits = slots_[slot].bits.load(std::memory_order_acquire);
      if (bits != 0) return decoded(bits);
      break;
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void FlightDistances::prepareEveryPair() const {
  std::call_once(everyPairOnce_, [&] {
    std::vector<double> table = paths_->distanceTable(stops_);
    if (!grid_) {
      everyPair_ = std::move(table);
      everyPairReady_.store(true, std::memory_order_release);
      return;
    }
    // Into the grid where a pair is not found yet (one found is kept: what was read stays).
    const std::size_t n = stops_.size();
    for (std::size_t a = 1; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) keepInGrid(a, b, table[a * n + b]);
  });
}

}  // namespace autowpt::geometry
