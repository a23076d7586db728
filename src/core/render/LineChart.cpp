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
/// The reference lines (dashed, grey, labelled at the right inside the frame) and the marked x
/// (dotted, labelled at the top), clipped at the frame.
template <typename Px, typename Py, typename Text>
void drawMarks(cairo_t* cr, const LineChart& chart, double left, double top, double w, double h, const Px& px, const Py& py,
               const Text& text) {
  cairo_save(cr);
  cairo_rectangle(cr, left, top, w, h);
  cairo_clip(cr);
  cairo_set_line_width(cr, 1.3);
  const double dash[] = {6.0, 4.0};
  for (const ReferenceLine& r : chart.references) {
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.5);
    cairo_set_dash(cr, dash, 2, 0.0);
    cairo_move_to(cr, left, py(r.y));
    cairo_line_to(cr, left + w, py(r.y));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    text(left + w - 6, py(r.y) - 5, r.label, 11, 1.0);
  }
  if (!chart.markLabel.empty()) {
    const double dots[] = {2.0, 3.0};
    cairo_set_source_rgb(cr, 0.2, 0.5, 0.2);
    cairo_set_dash(cr, dots, 2, 0.0);
    cairo_move_to(cr, px(chart.markX), top);
    cairo_line_to(cr, px(chart.markX), top + h);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    const bool rightHalf = px(chart.markX) > left + w / 2;
    text(px(chart.markX) + (rightHalf ? -5 : 5), top + 15, chart.markLabel, 11, rightHalf ? 1.0 : 0.0);
  }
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

  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  bool wholeX = true;  // x is an epoch (a whole number) whenever every x is: then no tick falls between two
  for (const Series& line : chart.series)
    for (std::size_t i = 0; i < std::min(line.x.size(), line.y.size()); ++i) {
      const double e = i < line.error.size() ? line.error[i] : 0.0;
      x0 = std::min(x0, line.x[i]);
      x1 = std::max(x1, line.x[i]);
      y0 = std::min(y0, line.y[i] - e);
      y1 = std::max(y1, line.y[i] + e);
      wholeX = wholeX && line.x[i] == std::floor(line.x[i]);
    }
  for (const ReferenceLine& r : chart.references) y0 = std::min(y0, r.y), y1 = std::max(y1, r.y);
  if (chart.logX && x0 <= x1 && !(x0 > 0.0)) throw InputError(path, "", "", "a chart with a logarithmic x axis needs every x above 0");
  if (!(x0 <= x1)) x0 = chart.logX ? 1 : 0, x1 = chart.logX ? 10 : 1, y0 = 0, y1 = 1;  // nothing to draw
  // Drawn coordinate of x: itself, or its logarithm.
  auto scaleX = [&](double v) { return chart.logX ? std::log10(v) : v; };
  x0 = scaleX(x0);
  x1 = scaleX(x1);
  if (chart.yLo < chart.yHi) y0 = chart.yLo, y1 = chart.yHi;
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) {  // a constant series sits in the middle, not on the bottom edge
    const double half = std::max(1.0, std::abs(y0) * 0.01);
    y0 -= half;
    y1 += half;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  if (chart.logX) {  // the end points' error bars inside the frame, not on it
    const double padX = 0.03 * (x1 - x0);
    x0 -= padX;
    x1 += padX;
  }
  const bool legend = std::any_of(chart.series.begin(), chart.series.end(), [](const Series& s) { return !s.name.empty(); });
  const double w = kWidth - kLeft - (legend ? kRightLegend : kRightPlain), h = kHeight - kTop - kBottom;
  auto px = [&](double v) { return kLeft + (scaleX(v) - x0) / (x1 - x0) * w; };
  auto py = [&](double v) { return kTop + (y1 - v) / (y1 - y0) * h; };
  auto text = [&](double x, double y, const std::string& s, double size, double align) {
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    cairo_move_to(cr, x - align * e.x_advance, y);
    cairo_show_text(cr, s.c_str());
  };

  // Grid and tick labels.
  cairo_set_line_width(cr, 0.7);
  const double ys = niceTickStep(y1 - y0, 6), xs = wholeX ? std::max(1.0, niceTickStep(x1 - x0, 8)) : niceTickStep(x1 - x0, 8);
  for (double v = std::ceil(y0 / ys) * ys; v <= y1; v += ys) {
    cairo_set_source_rgb(cr, 0.88, 0.89, 0.92);
    cairo_move_to(cr, kLeft, py(v));
    cairo_line_to(cr, kLeft + w, py(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    text(kLeft - 8, py(v) + 4, fmt::format("{:g}", std::abs(v) < 1e-9 * ys ? 0.0 : v), 11, 1.0);  // no "-0"
  }
  std::vector<double> xTicks;
  if (chart.logX) {
    for (double decade = std::pow(10.0, std::floor(x0)); std::log10(decade) <= x1; decade *= 10.0)
      for (double m : {1.0, 2.0, 5.0})
        if (const double v = m * decade; std::log10(v) >= x0 - 1e-12 && std::log10(v) <= x1 + 1e-12) xTicks.push_back(v);
  } else {
    for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9; v += xs) xTicks.push_back(v);
  }
  for (double v : xTicks) {
    if (chart.logX) {  // a log axis gets vertical grid lines too: where 10 lies is not obvious
      cairo_set_source_rgb(cr, 0.88, 0.89, 0.92);
      cairo_move_to(cr, px(v), kTop);
      cairo_line_to(cr, px(v), kTop + h);
      cairo_stroke(cr);
    }
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    text(px(v), kTop + h + 18, fmt::format("{:g}", v), 11, 0.5);
  }
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.3);
  cairo_rectangle(cr, kLeft, kTop, w, h);
  cairo_stroke(cr);

  // The series, each in its colour, error bars under the points, clipped at the frame; a legend
  // for named ones to the right of the frame.
  static constexpr double kColours[][3] = {{0.122, 0.467, 0.706}, {1.0, 0.498, 0.055}, {0.173, 0.627, 0.173}, {0.839, 0.153, 0.157},
                                           {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294}, {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498},
                                           {0.737, 0.741, 0.133}, {0.090, 0.745, 0.812}};
  constexpr std::size_t kNumColours = sizeof kColours / sizeof kColours[0];
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const Series& line = chart.series[k];
    const double* c = kColours[k % kNumColours];
    const std::size_t n = std::min(line.x.size(), line.y.size());
    cairo_save(cr);
    cairo_rectangle(cr, kLeft, kTop, w, h);
    cairo_clip(cr);
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_set_line_width(cr, 2.0);
    for (std::size_t i = 0; i < n; ++i) (i == 0 ? cairo_move_to : cairo_line_to)(cr, px(line.x[i]), py(line.y[i]));
    cairo_stroke(cr);
    cairo_set_line_width(cr, 1.2);
    for (std::size_t i = 0; i < n && i < line.error.size(); ++i) {
      const double top = py(line.y[i] + line.error[i]), bottom = py(line.y[i] - line.error[i]), x = px(line.x[i]);
      cairo_move_to(cr, x, top);
      cairo_line_to(cr, x, bottom);
      cairo_move_to(cr, x - 4, top);
      cairo_line_to(cr, x + 4, top);
      cairo_move_to(cr, x - 4, bottom);
      cairo_line_to(cr, x + 4, bottom);
      cairo_stroke(cr);
    }
    for (std::size_t i = 0; i < n && n <= 60; ++i) {
      cairo_arc(cr, px(line.x[i]), py(line.y[i]), 3.0, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    cairo_restore(cr);  // (the colour too)
    if (!line.name.empty()) {
      const double ly = kTop + 16 + 18 * static_cast<double>(k);
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      cairo_rectangle(cr, kLeft + w + 14, ly - 9, 18, 4);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
      text(kLeft + w + 38, ly - 3, line.name, 12, 0.0);
    }
  }

  drawMarks(cr, chart, kLeft, kTop, w, h, px, py, text);

  cairo_set_source_rgb(cr, 0.1, 0.1, 0.12);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  text(kLeft, 32, chart.title, 18, 0.0);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  if (!chart.note.empty()) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.35);
    text(kLeft, 54, chart.note, 12, 0.0);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.12);
  }
  text(kLeft + w / 2, kHeight - 22, chart.xLabel, 13, 0.5);
  cairo_save(cr);
  cairo_translate(cr, 28, kTop + h / 2);
  cairo_rotate(cr, -M_PI / 2);
  text(0, 0, chart.yLabel, 13, 0.5);
  cairo_restore(cr);

  std::string bytes;
  const cairo_status_t status = pngBytes(surface.get(), bytes);
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError(path, "", "", std::string("cannot be drawn: ") + cairo_status_to_string(status));
  io::writeTextFile(path, bytes);
}

}  // namespace autowpt::render
