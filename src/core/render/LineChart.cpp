#include "render/LineChart.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "io/FileText.h"
#include "render/CairoBytes.h"
#include "render/Ticks.h"
#include "system/InputError.h"

namespace autowpt::render {

namespace {
constexpr int kWidth = 900, kHeight = 560;
constexpr double kLeft = 100, kTop = 70, kBottom = 70;
constexpr double kRightPlain = 40, kRightLegend = 190;  ///< named series: their legend beside the plot, never on the data

}  // namespace

namespace {

/// The chart's frame: the drawn ranges (x as drawn: itself, or its logarithm), where the plot
/// lies on the page, and the mapping of data to the page.
struct Frame {
  cairo_t* cr;
  bool logX = false;
  bool wholeX = true;  ///< every x is a whole number (an epoch): no tick falls between two
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  double w = 0.0, h = 0.0;  ///< the plot, from (kLeft, kTop)

  double scaleX(double v) const { return logX ? std::log10(v) : v; }
  double px(double v) const { return kLeft + (scaleX(v) - x0) / (x1 - x0) * w; }
  double py(double v) const { return kTop + (y1 - v) / (y1 - y0) * h; }
  /// `s` at (x, y) in `size`, aligned by `align` of its width (0 left, 0.5 centred, 1 right).
  void text(double x, double y, const std::string& s, double size, double align) const {
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    cairo_move_to(cr, x - align * e.x_advance, y);
    cairo_show_text(cr, s.c_str());
  }
};

/// The ranges every series, error bar and reference line fits in (or the chart's own y range),
/// padded; a constant series sits in the middle, not on the bottom edge.
Frame frameOf(cairo_t* cr, const LineChart& chart, const std::string& path) {
  Frame f{cr};
  f.logX = chart.logX;
  for (const Series& line : chart.series)
    for (std::size_t i = 0; i < std::min(line.x.size(), line.y.size()); ++i) {
      const double e = i < line.error.size() ? line.error[i] : 0.0;
      f.x0 = std::min(f.x0, line.x[i]);
      f.x1 = std::max(f.x1, line.x[i]);
      f.y0 = std::min(f.y0, line.y[i] - e);
      f.y1 = std::max(f.y1, line.y[i] + e);
      f.wholeX = f.wholeX && line.x[i] == std::floor(line.x[i]);
    }
  for (const ReferenceLine& r : chart.references) f.y0 = std::min(f.y0, r.y), f.y1 = std::max(f.y1, r.y);
  if (chart.logX && f.x0 <= f.x1 && !(f.x0 > 0.0)) throw InputError(path, "", "", "a chart with a logarithmic x axis needs every x above 0");
  if (!(f.x0 <= f.x1)) f.x0 = chart.logX ? 1 : 0, f.x1 = chart.logX ? 10 : 1, f.y0 = 0, f.y1 = 1;  // nothing to draw
  f.x0 = f.scaleX(f.x0);
  f.x1 = f.scaleX(f.x1);
  if (chart.yLo < chart.yHi) f.y0 = chart.yLo, f.y1 = chart.yHi;
  if (f.x1 <= f.x0) f.x1 = f.x0 + 1;
  if (f.y1 <= f.y0) {
    const double half = std::max(1.0, std::abs(f.y0) * 0.01);
    f.y0 -= half;
    f.y1 += half;
  }
  const double pad = 0.05 * (f.y1 - f.y0);
  f.y0 -= pad;
  f.y1 += pad;
  if (chart.logX) {  // the end points' error bars inside the frame, not on it
    const double padX = 0.03 * (f.x1 - f.x0);
    f.x0 -= padX;
    f.x1 += padX;
  }
  const bool legend = std::any_of(chart.series.begin(), chart.series.end(), [](const Series& s) { return !s.name.empty(); });
  f.w = kWidth - kLeft - (legend ? kRightLegend : kRightPlain);
  f.h = kHeight - kTop - kBottom;
  return f;
}

/// Grid lines, tick labels and the frame's border.
void drawGrid(const Frame& f) {
  cairo_t* cr = f.cr;
  cairo_set_line_width(cr, 0.7);
  const double ys = niceTickStep(f.y1 - f.y0, 6), xs = f.wholeX ? std::max(1.0, niceTickStep(f.x1 - f.x0, 8)) : niceTickStep(f.x1 - f.x0, 8);
  for (double v = std::ceil(f.y0 / ys) * ys; v <= f.y1; v += ys) {
    cairo_set_source_rgb(cr, 0.88, 0.89, 0.92);
    cairo_move_to(cr, kLeft, f.py(v));
    cairo_line_to(cr, kLeft + f.w, f.py(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    f.text(kLeft - 8, f.py(v) + 4, fmt::format("{:g}", std::abs(v) < 1e-9 * ys ? 0.0 : v), 11, 1.0);  // no "-0"
  }
  std::vector<double> xTicks;
  if (f.logX) {
    for (double decade = std::pow(10.0, std::floor(f.x0)); std::log10(decade) <= f.x1; decade *= 10.0)
      for (double m : {1.0, 2.0, 5.0})
        if (const double v = m * decade; std::log10(v) >= f.x0 - 1e-12 && std::log10(v) <= f.x1 + 1e-12) xTicks.push_back(v);
  } else {
    for (double v = std::ceil(f.x0 / xs) * xs; v <= f.x1 + 1e-9; v += xs) xTicks.push_back(v);
  }
  for (double v : xTicks) {
    if (f.logX) {  // a log axis gets vertical grid lines too: where 10 lies is not obvious
      cairo_set_source_rgb(cr, 0.88, 0.89, 0.92);
      cairo_move_to(cr, f.px(v), kTop);
      cairo_line_to(cr, f.px(v), kTop + f.h);
      cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    f.text(f.px(v), kTop + f.h + 18, fmt::format("{:g}", v), 11, 0.5);
  }
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.3);
  cairo_rectangle(cr, kLeft, kTop, f.w, f.h);
  cairo_stroke(cr);
}

/// The series, each in its colour, error bars under the points, clipped at the frame; a legend
/// for named ones to the right of the frame.
void drawSeries(const Frame& f, const LineChart& chart) {
  static constexpr double kColours[][3] = {{0.122, 0.467, 0.706}, {1.0, 0.498, 0.055}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
                                           {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
                                           {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812}};
  constexpr std::size_t kNumColours = sizeof kColours / sizeof kColours[0];
  cairo_t* cr = f.cr;
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const Series& line = chart.series[k];
    const double* c = kColours[k % kNumColours];
    const std::size_t n = std::min(line.x.size(), line.y.size());
    cairo_save(cr);
    cairo_rectangle(cr, kLeft, kTop, f.w, f.h);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 2.0);
    for (std::size_t i = 0; i < n; ++i) (i == 0 ? cairo_move_to : cairo_line_to)(cr, f.px(line.x[i]), f.py(line.y[i]));
    cairo_stroke(cr);
    cairo_set_line_width(cr, 1.2);
    for (std::size_t i = 0; i < n && i < line.error.size(); ++i) {
      const double top = f.py(line.y[i] + line.error[i]), bottom = f.py(line.y[i] - line.error[i]), x = f.px(line.x[i]);
      cairo_move_to(cr, x, top);
      cairo_line_to(cr, x, bottom);
      cairo_move_to(cr, x - 4, top);
      cairo_line_to(cr, x + 4, top);
      cairo_move_to(cr, x - 4, bottom);
      cairo_line_to(cr, x + 4, bottom);
      cairo_stroke(cr);
    }
    for (std::size_t i = 0; i < n && n <= 60; ++i) {
      cairo_arc(cr, f.px(line.x[i]), f.py(line.y[i]), 3.0, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    cairo_restore(cr);  // (the colour too)
    if (!line.name.empty()) {
      const double ly = kTop + 16 + 18 * static_cast<double>(k);
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      cairo_rectangle(cr, kLeft + f.w + 14, ly - 9, 18, 4);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
      f.text(kLeft + f.w + 38, ly - 3, line.name, 12, 0.0);
    }
  }
}

/// The reference lines (dashed, grey, labelled at the right inside the frame) and the marked x
/// (dotted, labelled at the top), clipped at the frame.
void drawMarks(const Frame& f, const LineChart& chart) {
  cairo_t* cr = f.cr;
  cairo_save(cr);
  cairo_rectangle(cr, kLeft, kTop, f.w, f.h);
  cairo_clip(cr);
  cairo_set_line_width(cr, 1.3);
  const double dash[] = {6.0, 4.0};
  for (const ReferenceLine& r : chart.references) {
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.5);
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_move_to(cr, kLeft, f.py(r.y));
    cairo_line_to(cr, kLeft + f.w, f.py(r.y));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    f.text(kLeft + f.w - 6, f.py(r.y) - 5, r.label, 11, 1.0);
  }
  if (!chart.markLabel.empty()) {
    const double dots[] = {2.0, 3.0};
    cairo_set_source_rgb(cr, 0.2, 0.5, 0.2);
    cairo_set_dash(cr, dots, 2, 0.0);
    cairo_move_to(cr, f.px(chart.markX), kTop);
    cairo_line_to(cr, f.px(chart.markX), kTop + f.h);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    const bool rightHalf = f.px(chart.markX) > kLeft + f.w / 2;
    f.text(f.px(chart.markX) + (rightHalf ? -5 : 5), kTop + 15, chart.markLabel, 11, rightHalf ? 1.0 : 0.0);
  }
  cairo_restore(cr);
}

/// The title, the note under it and the axes' labels.
void drawLabels(const Frame& f, const LineChart& chart) {
  cairo_t* cr = f.cr;
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.12);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  f.text(kLeft, 32, chart.title, 18, 0.0);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  if (!chart.note.empty()) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.35);
    f.text(kLeft, 54, chart.note, 12, 0.0);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.12);
  }
  f.text(kLeft + f.w / 2, kHeight - 22, chart.xLabel, 13, 0.5);
  cairo_save(cr);
  cairo_translate(cr, 28, kTop + f.h / 2);
  cairo_rotate(cr, -M_PI / 2);
  f.text(0, 0, chart.yLabel, 13, 0.5);
  cairo_restore(cr);
}

}  // namespace

void renderLineChart(const LineChart& given, const std::string& path) {
  // One drawing path: a single series is a series without a name.
  LineChart chart = given;
  if (chart.series.empty()) chart.series.push_back({"", chart.x, chart.y, {}});
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0)
    throw InputError(path, "", "", "a chart is written as .png");
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, kWidth, kHeight), &cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> holder(cairo_create(surface.get()), &cairo_destroy);
  cairo_t* cr = holder.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const Frame frame = frameOf(cr, chart, path);
  drawGrid(frame);
  drawSeries(frame, chart);
  drawMarks(frame, chart);
  drawLabels(frame, chart);

  std::string bytes;
  const cairo_status_t status = pngBytes(surface.get(), bytes);
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError(path, "", "", std::string("cannot be drawn: ") + cairo_status_to_string(status));
  io::writeTextFile(path, bytes);
}

}  // namespace autowpt::render
