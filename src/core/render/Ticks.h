#pragma once
#include <cmath>

namespace autowpt::render {

/// A tick spacing of 1, 2 or 5 × 10^k giving about `count` ticks over `span`.
inline double niceTickStep(double span, int count) {
  const double raw = span / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * magnitude) return m * magnitude;
  return 10.0 * magnitude;
}

}  // namespace autowpt::render
