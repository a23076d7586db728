#pragma once
// Line charts with Cairo (PNG): one series (validation energy per training epoch), or several
// with a legend and error bars (an experiment's energy against the battery, per designer).

#include <string>
#include <vector>

namespace autowpt::render {

struct Series {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> error;  ///< optional: ± this at each point, drawn as an error bar
};

/// A horizontal line across the plot at y (a yardstick), labelled at its right end.
struct ReferenceLine {
  std::string label;
  double y = 0.0;
};

struct LineChart {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  std::vector<double> x;  ///< the single series (when `series` is empty)
  std::vector<double> y;
  std::vector<Series> series;  ///< several named series, in the map's colours, with a legend beside the plot
  std::string note;            ///< a line under the title: what the chart leaves out, or clips
  /// The y range drawn (lo < hi), when not every point's: what lies outside is clipped at the
  /// frame (say so in `note`). Unset (lo ≥ hi): every point and error bar fits.
  double yLo = 0.0, yHi = 0.0;
  /// x on a logarithmic scale (every x > 0), ticks at 1, 2, 5 × powers of ten: budgets of 1 … 60 s
  /// would otherwise crowd the short ones into the left edge.
  bool logX = false;
  std::vector<ReferenceLine> references{};  ///< drawn dashed, grey, inside the y range
  /// A vertical dotted line at markX (the selected epoch), labelled at its top; none when empty.
  std::string markLabel{};
  double markX = 0.0;
};

/// Writes `chart` to a PNG file; throws InputError for another extension or an unwritable path.
void renderLineChart(const LineChart& chart, const std::string& path);

}  // namespace autowpt::render
