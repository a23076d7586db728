#pragma once
// Threads for independent jobs: how many cores there are, what a thread count of 0 means, and a
// small pool that runs jobs on them (savings' shapes, the improver's searches side by side).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace autowpt {

/// The cores this process may use (at least 1).
inline int coreCount() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

/// A thread count as --threads takes it: 0 is every core, any other count itself.
template <typename Count>
Count threadsOrEveryCore(Count requested) {
  return requested > 0 ? requested : static_cast<Count>(coreCount());
}

/// Runs job(0) … job(count − 1) on up to `threads` threads, the calling one among them. Each job
/// writes only its own slot, so the result is the same on any number of threads.
template <typename Job>
void forEachInParallel(std::size_t count, std::size_t threads, const Job& job) {
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k = next++; k < count; k = next++) job(k);
  };
  std::vector<std::jthread> pool;
  for (std::size_t t = 1; t < std::min(count, threads); ++t) pool.emplace_back(work);
  work();
}

}  // namespace autowpt
