#include "render/LineChart.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "io/FileText.h"
#include "render/CairoBytes.h"
#include "render/Ticks.h"
#include "system/InputError.h"

namespace autowpt::render {

namespace {
constexpr int kWidth = 900, kHeight = 560;
constexpr double kLeft = 100, kRight = 40, kTop = 60, kBottom = 70;

}  // namespace

void renderLineChart(const LineChart& chart, const std::string& path) {
  if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0)
    throw InputError(path, "", "", "a chart is written as .png");
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, kWidth, kHeight), &cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> holder(cairo_create(surface.get()), &cairo_destroy);
  cairo_t* cr = holder.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  const std::size_t n = std::min(chart.x.size(), chart.y.size());
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (n > 0) {
    x0 = *std::min_element(chart.x.begin(), chart.x.begin() + static_cast<std::ptrdiff_t>(n));
    x1 = *std::max_element(chart.x.begin(), chart.x.begin() + static_cast<std::ptrdiff_t>(n));
    y0 = *std::min_element(chart.y.begin(), chart.y.begin() + static_cast<std::ptrdiff_t>(n));
    y1 = *std::max_element(chart.y.begin(), chart.y.begin() + static_cast<std::ptrdiff_t>(n));
  }
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) {  // a constant series sits in the middle, not on the bottom edge
    const double half = std::max(1.0, std::abs(y0) * 0.01);
    y0 -= half;
    y1 += half;
  }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  const double w = kWidth - kLeft - kRight, h = kHeight - kTop - kBottom;
  auto px = [&](double v) { return kLeft + (v - x0) / (x1 - x0) * w; };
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
  // x is an epoch (a whole number) whenever every x is: then no tick falls between two.
  const bool wholeX = std::all_of(chart.x.begin(), chart.x.begin() + static_cast<std::ptrdiff_t>(n),
                                  [](double v) { return v == std::floor(v); });
  const double ys = niceTickStep(y1 - y0, 6), xs = wholeX ? std::max(1.0, niceTickStep(x1 - x0, 8)) : niceTickStep(x1 - x0, 8);
  for (double v = std::ceil(y0 / ys) * ys; v <= y1; v += ys) {
    cairo_set_source_rgb(cr, 0.88, 0.89, 0.92);
    cairo_move_to(cr, kLeft, py(v));
    cairo_line_to(cr, kLeft + w, py(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    text(kLeft - 8, py(v) + 4, fmt::format("{:g}", v), 11, 1.0);
  }
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9; v += xs) {
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    text(px(v), kTop + h + 18, fmt::format("{:g}", v), 11, 0.5);
  }
  cairo_set_source_rgb(cr, 0.25, 0.25, 0.3);
  cairo_rectangle(cr, kLeft, kTop, w, h);
  cairo_stroke(cr);

  // The series.
  cairo_set_source_rgb(cr, 0.122, 0.467, 0.706);
  cairo_set_line_width(cr, 2.0);
  for (std::size_t i = 0; i < n; ++i) (i == 0 ? cairo_move_to : cairo_line_to)(cr, px(chart.x[i]), py(chart.y[i]));
  cairo_stroke(cr);
  for (std::size_t i = 0; i < n && n <= 60; ++i) {
    cairo_arc(cr, px(chart.x[i]), py(chart.y[i]), 3.0, 0, 2 * M_PI);
    cairo_fill(cr);
  }

  cairo_set_source_rgb(cr, 0.1, 0.1, 0.12);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  text(kLeft, 36, chart.title, 18, 0.0);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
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
