#include "geometry/FlightDistances.h"

#include <bit>
#include <cmath>
#include <limits>

namespace autowpt::geometry {

namespace {
constexpr std::uint64_t kSign = std::uint64_t{1} << 63;
}  // namespace

FlightDistances::FlightDistances(std::shared_ptr<const ClearPaths> paths, std::vector<Point> stops, std::size_t pairsPerStop)
    : paths_(std::move(paths)), stops_(std::move(stops)) {
  const std::size_t n = stops_.size();
  fromFirst_.assign(n, 0.0);
  if (n > 1) {
    const std::vector<Point> rest(stops_.begin() + 1, stops_.end());
    const std::vector<double> row = paths_->distancesFrom(stops_[0], rest);
    std::copy(row.begin(), row.end(), fromFirst_.begin() + 1);
  }
  const std::size_t pairs = n < 2 ? 0 : std::min(n * (n - 1) / 2, n * pairsPerStop);
  const std::size_t slots = std::bit_ceil(std::max<std::size_t>(64, 2 * pairs));
  slots_ = std::make_unique<Slot[]>(slots);
  memos_ = std::make_unique<std::atomic<ClearPaths::LegMemo*>[]>(n);
  for (std::size_t s = 0; s < n; ++s) memos_[s].store(nullptr, std::memory_order_relaxed);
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

double FlightDistances::kept(std::size_t a, std::size_t b) const {
  const std::uint64_t key = static_cast<std::uint64_t>(a) * stops_.size() + b + 1;
  // Fibonacci hashing spreads neighbouring keys; linear probing from there. Every thread probes
  // a key's slots in the same order and a slot once claimed stays so, so a pair is kept once.
  std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  double metres = 0.0;
  bool found = false;
  for (std::size_t probe = 0; probe <= mask_; ++probe, slot = (slot + 1) & mask_) {
    Slot& s = slots_[slot];
    std::uint64_t seen = s.key.load(std::memory_order_acquire);
    if (seen == 0) {
      if (!found) metres = find(a, b), found = true;
      if (used_.load(std::memory_order_relaxed) * 2 > mask_) return metres;  // half full: keep no more
      if (s.key.compare_exchange_strong(seen, key, std::memory_order_acq_rel)) {
        s.bits.store(std::bit_cast<std::uint64_t>(metres) | kSign, std::memory_order_release);
        used_.fetch_add(1, std::memory_order_relaxed);
        return metres;
      }
      // Another thread claimed the slot meanwhile (`seen` is now its key).
    }
    if (seen == key) {
      const std::uint64_t bits = s.bits.load(std::memory_order_acquire);
      if (bits != 0) return std::bit_cast<double>(bits & ~kSign);
      return found ? metres : find(a, b);  // still being written: find it too
    }
  }
  return found ? metres : find(a, b);
}

void FlightDistances::prepareEveryPair() const {
  std::call_once(everyPairOnce_, [&] {
    everyPair_ = paths_->distanceTable(stops_);
    everyPairReady_.store(true, std::memory_order_release);
  });
}

}  // namespace autowpt::geometry
