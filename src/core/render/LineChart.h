#pragma once
// A plain line chart with Cairo (PNG), e.g. validation energy per training epoch.

#include <string>
#include <vector>

namespace autowpt::render {

struct LineChart {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  std::vector<double> x;
  std::vector<double> y;
};

/// Writes `chart` to a PNG file; throws InputError for another extension or an unwritable path.
void renderLineChart(const LineChart& chart, const std::string& path);

}  // namespace autowpt::render
