#include "luxfield/image/polar.h"

#include <algorithm>
#include <cmath>

#include "luxfield/image/cairo_draw.h"
#include "luxfield/util/error.h"
#include "luxfield/util/math.h"

namespace luxfield {
namespace {

constexpr double kToRad = kPi / 180;

// The circle on the canvas: its centre and radius, and where a value at an angle lies.
struct PolarFrame {
  double cx, cy, radius, outer;
  double x(double angleDeg, double v) const {
    return cx + radius * v / outer * std::sin(angleDeg * kToRad);
  }
  double y(double angleDeg, double v) const {
    return cy + radius * v / outer * std::cos(angleDeg * kToRad);
  }
};

PolarFrame polarFrame(const PolarPlot& p) {
  double top = 0;
  for (const PolarSeries& s : p.series)
    for (double v : s.value)
      if (std::isfinite(v)) top = std::max(top, v);
  const double outer = p.rMax > 0 ? p.rMax : polarOuterRing(top);
  const double titleSpace = p.title.empty() ? 30 : 56,
               below = 30 + 22.0 * static_cast<double>(p.series.size()) + 40;
  const double radius =
      std::max(20.0, std::min(p.width / 2.0 - 44, (p.height - titleSpace - below) / 2 - 20));
  return {p.width / 2.0, titleSpace + 20 + radius, radius, outer};
}

std::string ringLabel(double v, double step) {
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

// Rings with their values up the top half of the vertical axis, spokes every 30 degrees with
// their angles outside the outer ring, the unit by the outer ring's value.
void drawGrid(cairo_t* cr, const PolarPlot& p, const PolarFrame& f) {
  cairo_set_line_width(cr, 1);
  const double step = polarRingStep(f.outer);
  for (double v = step; v <= f.outer * (1 + 1e-9); v += step) {
    setRgb(cr, v >= f.outer * (1 - 1e-9) ? 0x777777 : 0xd0d0d0);
    cairo_new_path(cr);
    cairo_arc(cr, f.cx, f.cy, f.radius * v / f.outer, 0, 2 * kPi);
    cairo_stroke(cr);
  }
  for (int a = -150; a <= 180; a += 30) {
    setRgb(cr, a % 90 == 0 ? 0x999999 : 0xd0d0d0);
    cairo_move_to(cr, f.cx, f.cy);
    cairo_line_to(cr, f.x(a, f.outer), f.y(a, f.outer));
    cairo_stroke(cr);
    const double lx = f.x(a, 1.09 * f.outer), ly = f.y(a, 1.09 * f.outer);
    setRgb(cr, 0x333333);
    cairo_set_font_size(cr, 12);
    drawText(cr, fmt::format("{}\u00b0", std::abs(a)), lx, ly, 0.5, 0.5);
  }
  cairo_set_font_size(cr, 11);
  for (double v = step; v <= f.outer * (1 + 1e-9); v += step) {
    setRgb(cr, 0x444444);
    drawText(cr, ringLabel(v, step), f.cx + 4, f.y(180, v) + 2, 0, 0);
  }
  cairo_set_font_size(cr, 13);
  setRgb(cr, 0x222222);
  drawText(cr, p.unit, f.cx + f.radius * 0.72, f.cy - f.radius * 0.86, 0, 1);
}

void setDash(cairo_t* cr, bool dashed) {
  const double dash[] = {7, 5};
  cairo_set_dash(cr, dash, dashed ? 2 : 0, 0);
}

void drawMarksAndSeries(cairo_t* cr, const PolarPlot& p, const PolarFrame& f) {
  cairo_save(cr);
  cairo_new_path(cr);
  cairo_arc(cr, f.cx, f.cy, f.radius, 0, 2 * kPi);
  cairo_clip(cr);
  for (const PolarMark& m : p.marks) {
    setRgb(cr, m.rgb);
    cairo_set_line_width(cr, 1.2);
    setDash(cr, true);
    cairo_move_to(cr, f.cx, f.cy);
    cairo_line_to(cr, f.x(m.angleDeg, f.outer), f.y(m.angleDeg, f.outer));
    cairo_stroke(cr);
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const PolarSeries& s : p.series) {
    setRgb(cr, s.rgb);
    cairo_set_line_width(cr, s.lineWidth);
    setDash(cr, s.dashed);
    bool pen = false;
    for (size_t i = 0; i < s.angleDeg.size() && i < s.value.size(); ++i) {
      if (!std::isfinite(s.angleDeg[i]) || !std::isfinite(s.value[i])) {
        pen = false;
        continue;
      }
      const double x = f.x(s.angleDeg[i], s.value[i]), y = f.y(s.angleDeg[i], s.value[i]);
      pen ? cairo_line_to(cr, x, y) : cairo_move_to(cr, x, y);
      pen = true;
    }
    cairo_stroke(cr);
  }
  cairo_restore(cr);
  setDash(cr, false);
  cairo_set_font_size(cr, 12);
  for (const PolarMark& m : p.marks) {
    setRgb(cr, m.rgb);
    drawText(cr, m.label, f.x(m.angleDeg, 0.62 * f.outer) + (m.angleDeg >= 0 ? 6 : -6),
             f.y(m.angleDeg, 0.62 * f.outer), m.angleDeg >= 0 ? 0 : 1, 0.5);
  }
}

// The legend under the circle, the note under it.
void drawLegend(cairo_t* cr, const PolarPlot& p, const PolarFrame& f) {
  double y = f.cy + 1.09 * f.radius + 26;
  cairo_set_font_size(cr, 13);
  for (const PolarSeries& s : p.series) {
    if (s.label.empty()) continue;
    setRgb(cr, s.rgb);
    cairo_set_line_width(cr, s.lineWidth);
    setDash(cr, s.dashed);
    cairo_move_to(cr, f.cx - 120, y);
    cairo_line_to(cr, f.cx - 84, y);
    cairo_stroke(cr);
    setDash(cr, false);
    setRgb(cr, 0x222222);
    drawText(cr, s.label, f.cx - 76, y, 0, 0.5);
    y += 22;
  }
  cairo_set_font_size(cr, 12);
  setRgb(cr, 0x444444);
  for (const std::string* note : {&p.note, &p.note2})
    if (!note->empty()) {
      drawText(cr, *note, f.cx, y + 4, 0.5, 0);
      y += 17;
    }
}

}  // namespace

double polarOuterRing(double maxValue) {
  if (!(maxValue > 0) || !std::isfinite(maxValue)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(maxValue)));
  for (double m : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (m * p >= maxValue * (1 - 1e-12)) return m * p;
  return 10 * p;
}

double polarRingStep(double outer) {
  const double p = std::pow(10.0, std::floor(std::log10(outer) + 1e-12));
  // Rings at round values: thirds of 1.5, 3 and 6, quarters of 2, 4 and 8, else fifths.
  const double m = outer / p;
  for (const auto& [mantissa, rings] :
       {std::pair{1.5, 3}, {3.0, 3}, {6.0, 3}, {2.0, 4}, {4.0, 4}, {8.0, 4}})
    if (std::abs(m - mantissa) < 1e-9) return outer / rings;
  return outer / 5;
}

void writePolarPlot(const std::filesystem::path& path, const PolarPlot& plot) {
  writeDrawing(path, plot.width, plot.height, "polar diagram", [&](cairo_t* cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    const PolarFrame f = polarFrame(plot);
    if (!plot.title.empty()) {
      cairo_set_font_size(cr, 16);
      setRgb(cr, 0x111111);
      drawText(cr, plot.title, plot.width / 2.0, 14, 0.5, 0);
    }
    drawGrid(cr, plot, f);
    drawMarksAndSeries(cr, plot, f);
    drawLegend(cr, plot, f);
  });
}

}  // namespace luxfield
