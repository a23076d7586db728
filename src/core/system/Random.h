#pragma once
// The one random number source of autowpt. std::mt19937_64 is specified bit for bit by the
// standard; the distributions on top of it are our own, because std's are not portable.

#include <cstdint>
#include <random>
#include <sstream>
#include <string>

namespace autowpt {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  std::uint64_t next() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (rejection sampling, no modulo bias).
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
    std::uint64_t x;
    do x = engine_(); while (x >= limit);
    return x % n;
  }

  /// The full generator state as text, and back (checkpoints resume bit for bit).
  std::string state() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  void setState(const std::string& text) {
    std::istringstream in(text);
    in >> engine_;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace autowpt
