#include "render/MapRenderer.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/FileText.h"
#include "io/Timeline.h"
#include "render/CairoBytes.h"
#include "render/Ticks.h"
#include "system/InputError.h"

namespace autowpt::render {

namespace {

struct Rgb {
  double r, g, b;
};

// Tableau 20: ten strong colours and their light partners, distinct and print-safe. Beyond 20
// UAVs the colours repeat with another dash pattern, and the legend draws each UAV's line as it
// is drawn on the map, so every route can be told from the others by colour and pattern.
constexpr std::array<Rgb, 20> kPalette = {{{0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173},
                                           {0.839, 0.153, 0.157}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
                                           {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133},
                                           {0.090, 0.745, 0.812}, {0.682, 0.780, 0.910}, {1.000, 0.733, 0.471},
                                           {0.596, 0.875, 0.541}, {1.000, 0.596, 0.588}, {0.773, 0.690, 0.835},
                                           {0.769, 0.612, 0.580}, {0.969, 0.714, 0.824}, {0.780, 0.780, 0.780},
                                           {0.859, 0.859, 0.553}, {0.620, 0.855, 0.898}}};

/// How route r is drawn: its colour and its dash pattern (solid for the first 20).
struct RouteStyle {
  Rgb colour;
  std::vector<double> dash;  ///< empty: solid
};
constexpr std::size_t kDashPatterns = 4;
constexpr std::size_t kRouteStyles = 20 * kDashPatterns;  ///< distinct (colour, dash) pairs
RouteStyle routeStyle(std::size_t r) {
  static const std::vector<std::vector<double>> kDashes = {{}, {7.0, 3.0}, {2.0, 2.5}, {8.0, 3.0, 2.0, 3.0}};
  return {kPalette[r % kPalette.size()], kDashes[(r / kPalette.size()) % kDashes.size()]};
}
void applyDash(cairo_t* cr, const RouteStyle& style) {
  cairo_set_dash(cr, style.dash.empty() ? nullptr : style.dash.data(), static_cast<int>(style.dash.size()), 0);
}

/// A tick value as text; −0 (round-off of a tick at the origin) prints as 0.
std::string tickLabel(double value, double step) { return fmt::format("{:g}", std::abs(value) < 1e-9 * step ? 0.0 : value); }

constexpr double kHeightPx = 900;
constexpr double kPlotLeft = 80, kPlotTop = 70, kPlotSize = 780;  // square plot box
constexpr double kLegendLeft = kPlotLeft + kPlotSize + 40;
constexpr double kLegendRowPx = 34;
// The battery chart beside the legend: each UAV's battery left over its mission time.
constexpr double kChartLeft = kLegendLeft + 330, kChartWidth = 440, kChartTop = kPlotTop + 20, kChartHeight = 440;
constexpr double kWidthPx = kChartLeft + kChartWidth + 40;

/// Maps scenario metres into the plot box, equal scale on both axes.
class Frame {
 public:
  Frame(const Scenario& s) {
    if (s.area) {
      lo_ = {0.0, 0.0};
      hi_ = {s.area->widthM, s.area->heightM};
    } else {
      lo_ = hi_ = s.depot;
      for (const Iotd& i : s.iotds) {
        lo_ = {std::min(lo_.x, i.position.x), std::min(lo_.y, i.position.y)};
        hi_ = {std::max(hi_.x, i.position.x), std::max(hi_.y, i.position.y)};
      }
      const double pad = 0.04 * std::max({hi_.x - lo_.x, hi_.y - lo_.y, 1.0});
      lo_ = {lo_.x - pad, lo_.y - pad};
      hi_ = {hi_.x + pad, hi_.y + pad};
    }
    const double span = std::max({hi_.x - lo_.x, hi_.y - lo_.y, 1e-9});
    scale_ = kPlotSize / span;
    // Centre the smaller side inside the square box.
    offsetX_ = kPlotLeft + (kPlotSize - (hi_.x - lo_.x) * scale_) / 2;
    offsetY_ = kPlotTop + (kPlotSize - (hi_.y - lo_.y) * scale_) / 2;
  }
  double x(double metres) const { return offsetX_ + (metres - lo_.x) * scale_; }
  double y(double metres) const { return offsetY_ + (hi_.y - metres) * scale_; }  // north up
  Point lo() const { return lo_; }
  Point hi() const { return hi_; }
  double scale() const { return scale_; }

 private:
  Point lo_, hi_;
  double scale_, offsetX_, offsetY_;
};


std::string kilojoules(double joules) { return fmt::format("{:.1f} kJ", joules / 1000.0); }
std::string metres(double m) { return m >= 10000.0 ? fmt::format("{:.1f} km", m / 1000.0) : fmt::format("{:.0f} m", m); }

class Painter {
 public:
  explicit Painter(cairo_t* cr) : cr_(cr) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  void colour(Rgb c, double alpha = 1.0) { cairo_set_source_rgba(cr_, c.r, c.g, c.b, alpha); }
  void text(double x, double y, const std::string& s, double size, bool bold = false, double alignRight = 0.0) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    cairo_move_to(cr_, x - alignRight * ext.x_advance, y);
    cairo_show_text(cr_, s.c_str());
  }
  /// `s` as it can be drawn in at most `width` px: control characters (a newline in a name)
  /// become spaces, and a text too wide is cut and ends in "…".
  std::string fitted(std::string s, double size, double width, bool bold = false) {
    for (char& c : s)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    auto widthOf = [&](const std::string& t) {
      cairo_text_extents_t ext;
      cairo_text_extents(cr_, t.c_str(), &ext);
      return ext.x_advance;
    };
    if (widthOf(s) <= width) return s;
    // Cut at a character boundary (never inside a UTF-8 sequence) until it fits with the ellipsis.
    while (!s.empty()) {
      do s.pop_back();
      while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80);
      if (!s.empty() && static_cast<unsigned char>(s.back()) >= 0xC0) s.pop_back();  // a lead byte left alone
      if (widthOf(s + "…") <= width) break;
    }
    return s + "…";
  }
  cairo_t* cr() const { return cr_; }

 private:
  cairo_t* cr_;
};

void drawAxes(Painter& p, const Frame& f, const Scenario& s) {
  cairo_t* cr = p.cr();
  const Point lo = f.lo(), hi = f.hi();
  // Area (or bounding box) background.
  p.colour({0.975, 0.98, 0.99});
  cairo_rectangle(cr, f.x(lo.x), f.y(hi.y), (hi.x - lo.x) * f.scale(), (hi.y - lo.y) * f.scale());
  cairo_fill(cr);
  const double step = niceTickStep(std::max(hi.x - lo.x, hi.y - lo.y), 8);
  cairo_set_line_width(cr, 0.6);
  for (double gx = std::ceil(lo.x / step) * step; gx <= hi.x + 1e-9; gx += step) {
    p.colour({0.85, 0.87, 0.9});
    cairo_move_to(cr, f.x(gx), f.y(lo.y));
    cairo_line_to(cr, f.x(gx), f.y(hi.y));
    cairo_stroke(cr);
    p.colour({0.3, 0.3, 0.3});
    // Labels clear of the depot's marker (7 px around its position) when it sits on the axis.
    p.text(f.x(gx), f.y(lo.y) + 22, tickLabel(gx, step), 11, false, 0.5);
  }
  for (double gy = std::ceil(lo.y / step) * step; gy <= hi.y + 1e-9; gy += step) {
    p.colour({0.85, 0.87, 0.9});
    cairo_move_to(cr, f.x(lo.x), f.y(gy));
    cairo_line_to(cr, f.x(hi.x), f.y(gy));
    cairo_stroke(cr);
    p.colour({0.3, 0.3, 0.3});
    p.text(f.x(lo.x) - 11, f.y(gy) + 4, tickLabel(gy, step), 11, false, 1.0);
  }
  p.colour({0.25, 0.25, 0.3});
  cairo_set_line_width(cr, 1.2);
  cairo_rectangle(cr, f.x(lo.x), f.y(hi.y), (hi.x - lo.x) * f.scale(), (hi.y - lo.y) * f.scale());
  cairo_stroke(cr);
  const bool geodetic = s.isGeodetic();
  p.text(f.x((lo.x + hi.x) / 2), f.y(lo.y) + 40, geodetic ? "east of the data center (m)" : "x (m)", 13, false, 0.5);
  cairo_save(cr);
  cairo_translate(cr, f.x(lo.x) - 58, f.y((lo.y + hi.y) / 2));
  cairo_rotate(cr, -M_PI / 2);
  p.text(0, 0, geodetic ? "north of the data center (m)" : "y (m)", 13, false, 0.5);
  cairo_restore(cr);
}

/// The battery chart's axes: battery left (%) or energy used (kJ) against the time since takeoff.
struct BatteryAxes {
  double battery = 0.0;  ///< J (+inf: unlimited)
  bool limited = true;
  double tMax = 1.0, yMax = 100.0, yMin = 0.0, yStep = 1.0, tStep = 1.0;

  /// y after `usedJ` since takeoff: % of the battery left, or kJ used.
  double value(double usedJ) const { return limited ? 100.0 * (battery - usedJ) / battery : usedJ / 1000.0; }
  double px(double t) const { return kChartLeft + t / tMax * kChartWidth; }
  double py(double v) const { return kChartTop + (yMax - v) / (yMax - yMin) * kChartHeight; }
};

BatteryAxes batteryAxes(double battery, const std::vector<io::RouteTimeline>& timelines) {
  BatteryAxes a;
  a.battery = battery;
  a.limited = std::isfinite(battery);
  a.yMax = a.limited ? 100.0 : 1e-3;
  for (const io::RouteTimeline& t : timelines) {
    a.tMax = std::max(a.tMax, t.returnS);
    const double end = a.value(t.energyUsedJ);
    a.yMax = std::max(a.yMax, end);
    a.yMin = std::min(a.yMin, end);
  }
  a.yStep = niceTickStep(a.yMax - a.yMin, 5);
  a.tStep = niceTickStep(a.tMax, 5);
  a.yMax = std::ceil(a.yMax / a.yStep - 1e-9) * a.yStep;
  return a;
}

/// The chart's title, grid, ticks, frame and axis labels.
void drawBatteryFrame(Painter& p, const BatteryAxes& a) {
  cairo_t* cr = p.cr();
  const bool limited = a.limited;
  const double yMin = a.yMin, yMax = a.yMax, yStep = a.yStep, tMax = a.tMax, tStep = a.tStep;
  auto px = [&](double t) { return a.px(t); };
  auto py = [&](double v) { return a.py(v); };
  p.colour({0.1, 0.1, 0.12});
  p.text(kChartLeft, kChartTop - 24, limited ? "battery left along each route" : "energy used along each route", 14, true);
  cairo_set_line_width(cr, 0.6);
  for (double v = std::ceil(yMin / yStep) * yStep; v <= yMax + 1e-9; v += yStep) {
    p.colour({0.85, 0.87, 0.9});
    cairo_move_to(cr, kChartLeft, py(v));
    cairo_line_to(cr, kChartLeft + kChartWidth, py(v));
    cairo_stroke(cr);
    p.colour({0.3, 0.3, 0.3});
    p.text(kChartLeft - 8, py(v) + 4, tickLabel(v, yStep), 11, false, 1.0);
  }
  for (double t = 0.0; t <= tMax + 1e-9; t += tStep) {
    p.colour({0.3, 0.3, 0.3});
    p.text(px(t), kChartTop + kChartHeight + 18, tickLabel(t, tStep), 11, false, 0.5);
  }
  p.colour({0.25, 0.25, 0.3});
  cairo_set_line_width(cr, 1.2);
  cairo_rectangle(cr, kChartLeft, kChartTop, kChartWidth, kChartHeight);
  cairo_stroke(cr);
  p.text(kChartLeft + kChartWidth / 2, kChartTop + kChartHeight + 40, "time since takeoff (s)", 13, false, 0.5);
  cairo_save(cr);
  cairo_translate(cr, kChartLeft - 50, kChartTop + kChartHeight / 2);
  cairo_rotate(cr, -M_PI / 2);
  p.text(0, 0, limited ? "battery left (%)" : "energy used (kJ)", 13, false, 0.5);
  cairo_restore(cr);
}

/// Each UAV's line in its map style, and its name at its return: UAVs at one power drain their
/// batteries alike, so the lines lie close, and the names are pushed apart where they would
/// overlap.
void drawBatteryLines(Painter& p, const BatteryAxes& a, const std::vector<io::RouteTimeline>& timelines, const PlanReport& report) {
  cairo_t* cr = p.cr();
  auto px = [&](double t) { return a.px(t); };
  auto py = [&](double v) { return a.py(v); };
  auto value = [&](double usedJ) { return a.value(usedJ); };
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t r = 0; r < timelines.size(); ++r) {
    const io::RouteTimeline& t = timelines[r];
    const RouteStyle style = routeStyle(r);
    p.colour(style.colour, 0.9);
    cairo_set_line_width(cr, 1.8);
    applyDash(cr, style);
    cairo_move_to(cr, px(0.0), py(value(0.0)));
    for (std::size_t k = 0; k < t.stops.size(); ++k) {
      const io::TimelineStop& stop = t.stops[k];
      // At the arrival the flight's energy is spent, at the departure the stop's too.
      cairo_line_to(cr, px(stop.arrivalS), py(value(stop.energyUsedJ - report.routes[r].stops[k].energyJ)));
      cairo_line_to(cr, px(stop.departureS), py(value(stop.energyUsedJ)));
    }
    cairo_line_to(cr, px(t.returnS), py(value(t.energyUsedJ)));
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  constexpr double kLabelGap = 12.0;
  std::vector<std::pair<double, std::size_t>> ends;  // (label y, route); none where they would not fit beside the panel
  if (static_cast<double>(timelines.size()) * kLabelGap <= kChartHeight)
    for (std::size_t r = 0; r < timelines.size(); ++r) ends.emplace_back(py(value(timelines[r].energyUsedJ)), r);
  std::sort(ends.begin(), ends.end());
  for (std::size_t k = 1; k < ends.size(); ++k) ends[k].first = std::max(ends[k].first, ends[k - 1].first + kLabelGap);
  // Names pushed below the frame move the stack up instead.
  if (!ends.empty()) ends.back().first = std::min(ends.back().first, kChartTop + kChartHeight - 4.0);
  for (std::size_t k = ends.size(); k-- > 1;) ends[k - 1].first = std::min(ends[k - 1].first, ends[k].first - kLabelGap);
  for (const auto& [y, r] : ends) {
    const double x = px(timelines[r].returnS);
    const bool inside = x + 50 > kChartLeft + kChartWidth;  // near the right edge: the name goes left of the end
    p.colour(routeStyle(r).colour);
    p.text(inside ? x - 4 : x + 4, y + 4, fmt::format("UAV {}", timelines[r].uav), 10, true, inside ? 1.0 : 0.0);
  }
}

/// Under the chart: the tightest route (the least battery at a return, or the most energy
/// used), the last UAV back, and the powers every UAV draws (why the lines lie close).
void drawBatteryNotes(Painter& p, const Scenario& s, double battery, const std::vector<io::RouteTimeline>& timelines) {
  const bool limited = std::isfinite(battery);
  if (!timelines.empty()) {
    std::size_t tightest = 0;
    for (std::size_t r = 1; r < timelines.size(); ++r)
      if (timelines[r].energyUsedJ > timelines[tightest].energyUsedJ) tightest = r;
    const io::RouteTimeline& t = timelines[tightest];
    p.colour({0.1, 0.1, 0.12});
    const std::string note =
        limited ? fmt::format("least at a return: UAV {}, {:.1f} % ({})", t.uav, 100.0 * t.batteryLeftJ / battery, kilojoules(t.batteryLeftJ))
                : fmt::format("most used: UAV {}, {} (no battery limit)", t.uav, kilojoules(t.energyUsedJ));
    p.text(kChartLeft, kChartTop + kChartHeight + 70, note, 12);
    const auto last = std::max_element(timelines.begin(), timelines.end(),
                                       [](const io::RouteTimeline& a, const io::RouteTimeline& b) { return a.returnS < b.returnS; });
    p.text(kChartLeft, kChartTop + kChartHeight + 90, fmt::format("last back: UAV {} after {:.0f} s", last->uav, last->returnS), 12);
    // Why the lines lie close: every UAV draws one of these powers at any moment.
    const UavSpec& uav = s.uav;
    const double chargingW = uav.hoverPowerW + uav.wptPowerW, collectingW = uav.hoverPowerW + uav.collectPowerW;
    const std::string stops = std::lround(chargingW) == std::lround(collectingW) ? fmt::format("{:.0f} W charging or collecting", chargingW)
                                                       : fmt::format("{:.0f} W charging, {:.0f} W collecting", chargingW, collectingW);
    p.text(kChartLeft, kChartTop + kChartHeight + 110, fmt::format("every UAV draws {:.0f} W flying, {}", uav.flightPowerW, stops), 12);
  }
}

/// Battery left (%, or energy used in kJ with an unlimited battery) against the time since
/// takeoff, one line per UAV in its map style: flights and hovers are straight segments from
/// each arrival to each departure (exact at every arrival, departure and the return).
void drawBatteryChart(Painter& p, const Scenario& s, const PlanReport& report) {
  const ProblemData problem(s);
  const std::vector<io::RouteTimeline> timelines = io::routeTimelines(problem, report);
  const BatteryAxes axes = batteryAxes(problem.batteryJ(), timelines);
  drawBatteryFrame(p, axes);
  drawBatteryLines(p, axes, timelines, report);
  drawBatteryNotes(p, s, problem.batteryJ(), timelines);
}

/// The IoTD markers' sizes: by data, scaled with the field's crowding (at a few hundred IoTDs
/// the paper-sized marks, at tens of thousands dots, so that the routes still show between them).
struct MarkerSizes {
  double crowding = 1.0;  ///< 1 up to 400 IoTDs, then falling with the square root of their number
  double scale = 1.0, minData = 0.0, maxData = 0.0;
  double radius(double dataMb) const { return scale * (2.0 + 4.0 * std::sqrt(maxData > 0 ? dataMb / maxData : 0.0)); }
};

MarkerSizes markerSizes(const Scenario& s) {
  MarkerSizes m;
  m.crowding = std::min(1.0, std::sqrt(400.0 / std::max<double>(1.0, static_cast<double>(s.iotds.size()))));
  m.scale = std::max(0.2, m.crowding);
  m.minData = s.iotds.empty() ? 0.0 : s.iotds.front().dataMb;
  for (const Iotd& i : s.iotds) {
    m.maxData = std::max(m.maxData, i.dataMb);
    m.minData = std::min(m.minData, i.dataMb);
  }
  return m;
}

/// The no-fly zones under everything: hatched in red, their courtyards left clear, each named.
void drawZones(Painter& p, const Frame& f, const Scenario& s) {
  cairo_t* cr = p.cr();
  cairo_save(cr);  // a zone reaching beyond the field is cut at the plot's edge
  cairo_rectangle(cr, kPlotLeft, kPlotTop, kPlotSize, kPlotSize);
  cairo_clip(cr);
  for (const NoFlyZone& zone : s.noFlyZones) {
    auto ring = [&](const Ring& corners) {
      cairo_move_to(cr, f.x(corners[0].x), f.y(corners[0].y));
      for (std::size_t k = 1; k < corners.size(); ++k) cairo_line_to(cr, f.x(corners[k].x), f.y(corners[k].y));
      cairo_close_path(cr);
    };
    cairo_new_path(cr);
    ring(zone.outer);
    for (const Ring& hole : zone.holes) ring(hole);
    cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
    cairo_path_t* outline = cairo_copy_path(cr);
    p.colour({0.85, 0.2, 0.15}, 0.12);
    cairo_fill_preserve(cr);
    // Hatching: diagonal lines clipped to the zone, every 6 px.
    cairo_save(cr);
    cairo_clip(cr);
    double x0, y0, x1, y1;
    cairo_clip_extents(cr, &x0, &y0, &x1, &y1);
    p.colour({0.75, 0.15, 0.1}, 0.55);
    cairo_set_line_width(cr, 0.8);
    for (double c = x0 - (y1 - y0); c < x1; c += 6.0) {
      cairo_move_to(cr, c, y1);
      cairo_line_to(cr, c + (y1 - y0), y0);
    }
    cairo_stroke(cr);
    cairo_restore(cr);
    cairo_new_path(cr);
    cairo_append_path(cr, outline);
    cairo_path_destroy(outline);
    p.colour({0.7, 0.1, 0.05}, 0.9);
    cairo_set_line_width(cr, 1.2);
    cairo_stroke(cr);
    cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
    // The name at the top of its box, centred.
    double left = INFINITY, right = -INFINITY, top = -INFINITY;
    for (const Point& q : zone.outer) left = std::min(left, q.x), right = std::max(right, q.x), top = std::max(top, q.y);
    p.colour({0.55, 0.05, 0.0});
    p.text(f.x((left + right) / 2), f.y(top) - 4, p.fitted(zone.name, 11, 220), 11, false, 0.5);
  }
  cairo_restore(cr);
}

/// The routes (hairlines in a crowded field), then the IoTD markers in their route's colour, then
/// the data center.
void drawField(Painter& p, const Frame& f, const Scenario& s, const PlanReport& report, const MarkerSizes& markers) {
  cairo_t* cr = p.cr();
  std::vector<int> routeOf(s.iotds.size(), -1);
  for (std::size_t r = 0; r < report.routes.size(); ++r)
    for (const StopReport& stop : report.routes[r].stops)
      if (stop.iotd < routeOf.size()) routeOf[stop.iotd] = static_cast<int>(r);

  const double lineWidth = std::max(0.35, 1.6 * markers.crowding);
  const double markerScale = markers.scale;
  const bool outlined = s.iotds.size() <= 2000;  // outlines of tiny markers would be all one sees

  // Routes first, markers on top.
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (std::size_t r = 0; r < report.routes.size(); ++r) {
    const RouteReport& route = report.routes[r];
    const RouteStyle style = routeStyle(r);
    p.colour(style.colour, 0.9);
    cairo_set_line_width(cr, lineWidth);
    applyDash(cr, style);
    cairo_move_to(cr, f.x(s.depot.x), f.y(s.depot.y));
    auto detour = [&](std::size_t leg) {
      for (const Point& q : route.viaOf(leg)) cairo_line_to(cr, f.x(q.x), f.y(q.y));
    };
    for (std::size_t k = 0; k < route.stops.size(); ++k) {
      detour(k);
      const Point q = s.iotds[route.stops[k].iotd].position;
      cairo_line_to(cr, f.x(q.x), f.y(q.y));
    }
    detour(route.stops.size());
    cairo_line_to(cr, f.x(s.depot.x), f.y(s.depot.y));
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);

  for (std::size_t i = 0; i < s.iotds.size(); ++i) {
    const Point q = s.iotds[i].position;
    const Rgb c = routeOf[i] >= 0 ? routeStyle(static_cast<std::size_t>(routeOf[i])).colour : Rgb{0.6, 0.6, 0.6};
    cairo_arc(cr, f.x(q.x), f.y(q.y), markers.radius(s.iotds[i].dataMb), 0, 2 * M_PI);
    p.colour(c, 0.85);
    if (!outlined) {
      cairo_fill(cr);
      continue;
    }
    cairo_fill_preserve(cr);
    p.colour({0.15, 0.15, 0.15}, 0.8);
    cairo_set_line_width(cr, 0.6 * markerScale);
    cairo_stroke(cr);
  }
  // Data center.
  const double dx = f.x(s.depot.x), dy = f.y(s.depot.y);
  p.colour({0.05, 0.05, 0.1});
  cairo_rectangle(cr, dx - 7, dy - 7, 14, 14);
  cairo_fill(cr);
  p.colour({1, 1, 1});
  cairo_rectangle(cr, dx - 3, dy - 3, 6, 6);
  cairo_fill(cr);
}

/// The title and the plan's figures above the map.
void drawTitle(Painter& p, const Scenario& s, const PlanReport& report) {
  p.colour({0.1, 0.1, 0.12});
  const std::string title = fmt::format("{} — {}", s.name, report.solver.empty() ? "plan" : report.solver);
  p.text(kPlotLeft, 32, p.fitted(title, 20, kWidthPx - kPlotLeft - 20, true), 20, true);
  p.text(kPlotLeft, 55,
         fmt::format("{} IoTDs · {} UAV{} · total energy {} (flight {} + hover {}) · flight {}",
                     s.iotds.size(), report.uavCount, report.uavCount == 1 ? "" : "s",
                     kilojoules(report.totalEnergyJ), kilojoules(report.flightEnergyJ),
                     kilojoules(report.hoverEnergyJ), metres(report.totalDistanceM)),
         13);
}

/// The legend beside the map: one row per UAV (as many as fit), how the styles repeat, the
/// markers' key.
void drawLegend(Painter& p, const Scenario& s, const PlanReport& report, const MarkerSizes& markers) {
  cairo_t* cr = p.cr();
  const double minData = markers.minData, maxData = markers.maxData;
  double y = kPlotTop + 10;
  p.text(kLegendLeft, y, fmt::format("{} UAV{}", report.uavCount, report.uavCount == 1 ? "" : "s"), 16, true);
  y += 22;
  p.text(kLegendLeft, y, fmt::format("total {}", kilojoules(report.totalEnergyJ)), 13, true);
  y += 26;
  const double batteryJ = s.uav.batteryJoules();
  // As many UAV rows as fit above the marker key (about 120 px); the rest are counted.
  const double keyPx = 130.0;
  const auto fit = static_cast<std::size_t>(std::max(0.0, (kHeightPx - keyPx - y) / kLegendRowPx));
  const std::size_t rows = report.routes.size() <= fit ? report.routes.size() : (fit > 0 ? fit - 1 : 0);
  for (std::size_t r = 0; r < rows; ++r) {
    const RouteReport& route = report.routes[r];
    const RouteStyle style = routeStyle(r);
    p.colour(style.colour);
    cairo_set_line_width(cr, 3.0);
    applyDash(cr, style);
    cairo_move_to(cr, kLegendLeft, y - 5);
    cairo_line_to(cr, kLegendLeft + 24, y - 5);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    p.colour({0.1, 0.1, 0.12});
    p.text(kLegendLeft + 30, y, fmt::format("UAV {}: {} IoTDs, {}", route.uav, route.stops.size(), metres(route.distanceM)), 12);
    const std::string battery = std::isfinite(batteryJ) ? fmt::format(" ({:.0f}% battery)", 100.0 * route.energyJ / batteryJ) : "";
    p.text(kLegendLeft + 30, y + 15, kilojoules(route.energyJ) + battery + fmt::format(", {:.1f} MB", route.dataMb), 11);
    y += kLegendRowPx;
  }
  if (rows < report.routes.size()) {
    p.colour({0.1, 0.1, 0.12});
    p.text(kLegendLeft, y, fmt::format("… and {} more UAV{}", report.routes.size() - rows, report.routes.size() - rows == 1 ? "" : "s"), 12, true);
    y += 24;
  }
  if (report.routes.size() > kRouteStyles) {  // say how the styles repeat rather than pretend they don't
    p.colour({0.1, 0.1, 0.12});
    p.text(kLegendLeft, y, fmt::format("line styles repeat every {} UAVs (UAV k as UAV k − {})", kRouteStyles, kRouteStyles), 11);
    y += 20;
  }
  // Marker key.
  y += 10;
  p.colour({0.1, 0.1, 0.12});
  p.text(kLegendLeft, y, "IoTD data", 12, true);
  y += 18;
  // The smallest, middle and largest size, each once (one row when every IoTD holds the same).
  std::vector<double> keySizes;
  for (double dataMb : {minData, 0.5 * (minData + maxData), maxData})
    if (keySizes.empty() || fmt::format("{:.2f}", dataMb) != fmt::format("{:.2f}", keySizes.back())) keySizes.push_back(dataMb);
  for (double dataMb : keySizes) {
    cairo_arc(cr, kLegendLeft + 8, y - 4, std::max(1.5, markers.radius(dataMb)), 0, 2 * M_PI);
    p.colour({0.6, 0.6, 0.6}, 0.85);
    cairo_fill(cr);
    p.colour({0.1, 0.1, 0.12});
    p.text(kLegendLeft + 24, y, fmt::format("{:.2f} MB", dataMb), 11);
    y += 18;
  }
  p.colour({0.05, 0.05, 0.1});
  cairo_rectangle(cr, kLegendLeft + 2, y - 10, 12, 12);
  cairo_fill(cr);
  p.text(kLegendLeft + 24, y, "data center", 11);
  if (s.hasNoFlyZones()) {
    y += 18;
    p.colour({0.85, 0.2, 0.15}, 0.25);
    cairo_rectangle(cr, kLegendLeft + 2, y - 10, 12, 12);
    cairo_fill_preserve(cr);
    p.colour({0.7, 0.1, 0.05}, 0.9);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    p.colour({0.1, 0.1, 0.12});
    p.text(kLegendLeft + 24, y, fmt::format("no-fly zone ({} m clearance)", fmt::format("{:g}", s.clearanceM)), 11);
  }
}

void renderTo(cairo_t* cr, const Scenario& s, const PlanReport& report) {
  Painter p(cr);
  p.colour({1, 1, 1});
  cairo_paint(cr);
  const Frame f(s);
  drawAxes(p, f, s);
  const MarkerSizes markers = markerSizes(s);
  drawZones(p, f, s);
  drawField(p, f, s, report, markers);
  drawTitle(p, s, report);
  drawLegend(p, s, report, markers);
  drawBatteryChart(p, s, report);
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

void checkMapPath(const std::string& path) {
  // /dev/null takes any output (the map is drawn, as SVG, and discarded: a dry run).
  if (path == "/dev/null") return;
  if (!endsWith(path, ".svg") && !endsWith(path, ".png"))
    throw InputError("--map", "", path, "must end in .svg or .png");
}

std::string renderMapBytes(const Scenario& scenario, const PlanReport& report, const std::string& path) {
  checkMapPath(path);
  const bool svg = !endsWith(path, ".png");
  std::string bytes;
  using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
  SurfacePtr surface(svg ? cairo_svg_surface_create_for_stream(&appendToString, &bytes, kWidthPx, kHeightPx)
                         : cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(kWidthPx), static_cast<int>(kHeightPx)),
                     &cairo_surface_destroy);
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(fmt::format("{}: cannot create the map: {}", path,
                                         cairo_status_to_string(cairo_surface_status(surface.get()))));
  {
    std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()), &cairo_destroy);
    renderTo(cr.get(), scenario, report);
  }
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (!svg) status = pngBytes(surface.get(), bytes);
  cairo_surface_finish(surface.get());  // an SVG surface writes its last bytes here
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface.get());
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(fmt::format("{}: cannot draw the map: {}", path, cairo_status_to_string(status)));
  return bytes;
}

void renderMap(const Scenario& scenario, const PlanReport& report, const std::string& path) {
  io::writeTextFile(path, renderMapBytes(scenario, report, path));
}

}  // namespace autowpt::render
