#include "luxfield/image/plot.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "luxfield/image/cairo_draw.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/math.h"

namespace luxfield {
namespace {

// 1, 2 or 5 times a power of ten, close to range / targetTicks.
double niceStep(double range, int targetTicks) {
  const double raw = range / targetTicks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

std::string tickLabel(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0;
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return fmt::format("{:.{}f}", v, decimals);
}

// The frame on the canvas and the data range it shows: x0..x1 across left..right, y0..y1 up
// from bottom to top.
struct PlotFrame {
  double x0, x1, y0, y1, left, right, top, bottom;
  double X(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  double Y(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

PlotFrame plotFrame(const Plot& p) {
  const double W = p.width, H = p.height;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : p.series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (!(x1 > x0)) {
    x0 = 0;
    x1 = 1;
  }
  if (!(y1 > y0)) {
    y0 -= 0.5;
    y1 += 0.5;
  }
  const double padY = 0.06 * (y1 - y0);
  x0 = p.xMin.value_or(x0);
  x1 = p.xMax.value_or(x1);
  y0 = p.yMin.value_or(y0 - padY);
  y1 = p.yMax.value_or(y1 + padY);

  return {x0, x1, y0, y1, 78, W - 24, p.title.empty() ? 20.0 : 48.0, H - 62};
}

// Grid, ticks and their labels, the zero line, the frame.
void drawAxes(cairo_t* cr, const Plot& p, const PlotFrame& f) {
  const double x0 = f.x0, x1 = f.x1, y0 = f.y0, y1 = f.y1, left = f.left, right = f.right,
               top = f.top, bottom = f.bottom;
  auto X = [&](double x) { return f.X(x); };
  auto Y = [&](double y) { return f.Y(y); };
  cairo_set_font_size(cr, 13);
  cairo_set_line_width(cr, 1);
  const double sx = niceStep(x1 - x0, 8), sy = niceStep(y1 - y0, 6);
  for (double v = std::ceil(x0 / sx) * sx; v <= x1 + 1e-9 * sx; v += sx) {
    setRgb(cr, 0xe6e6e6);
    cairo_move_to(cr, X(v), top);
    cairo_line_to(cr, X(v), bottom);
    cairo_stroke(cr);
    setRgb(cr, 0x333333);
    cairo_move_to(cr, X(v), bottom);
    cairo_line_to(cr, X(v), bottom + 5);
    cairo_stroke(cr);
    drawText(cr, tickLabel(v, sx), X(v), bottom + 9, 0.5, 0);
  }
  for (double v = std::ceil(y0 / sy) * sy; v <= y1 + 1e-9 * sy; v += sy) {
    setRgb(cr, 0xe6e6e6);
    cairo_move_to(cr, left, Y(v));
    cairo_line_to(cr, right, Y(v));
    cairo_stroke(cr);
    setRgb(cr, 0x333333);
    cairo_move_to(cr, left - 5, Y(v));
    cairo_line_to(cr, left, Y(v));
    cairo_stroke(cr);
    drawText(cr, tickLabel(v, sy), left - 9, Y(v), 1, 0.5);
  }
  if (p.zeroLine && y0 < 0 && y1 > 0) {
    setRgb(cr, 0x888888);
    cairo_move_to(cr, left, Y(0));
    cairo_line_to(cr, right, Y(0));
    cairo_stroke(cr);
  }
  setRgb(cr, 0x333333);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_stroke(cr);
}

// The series, clipped to the frame.
void drawSeries(cairo_t* cr, const Plot& p, const PlotFrame& f) {
  const double left = f.left, right = f.right, top = f.top, bottom = f.bottom;
  auto X = [&](double x) { return f.X(x); };
  auto Y = [&](double y) { return f.Y(y); };
  cairo_save(cr);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (const auto& s : p.series) {
    setRgb(cr, s.rgb);
    cairo_set_line_width(cr, s.lineWidth);
    const double dash[] = {7, 5};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    bool pen = false;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      if (pen)
        cairo_line_to(cr, X(s.x[i]), Y(s.y[i]));
      else
        cairo_move_to(cr, X(s.x[i]), Y(s.y[i]));
      pen = true;
    }
    cairo_stroke(cr);
  }
  cairo_restore(cr);
}

// The legend, top right, sized to its longest label.
void drawLegend(cairo_t* cr, const Plot& p, const PlotFrame& f) {
  const double right = f.right, top = f.top;
  cairo_set_font_size(cr, 13);
  double labelWidth = 0;
  for (const auto& s : p.series) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.label.c_str(), &e);
    labelWidth = std::max(labelWidth, e.x_advance);
  }
  const double lx = right - labelWidth - 52;
  double ly = top + 16;
  for (const auto& s : p.series) {
    if (s.label.empty()) continue;
    setRgb(cr, s.rgb);
    cairo_set_line_width(cr, s.lineWidth);
    const double dash[] = {7, 5};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    cairo_move_to(cr, lx, ly);
    cairo_line_to(cr, lx + 30, ly);
    cairo_stroke(cr);
    cairo_set_dash(cr, dash, 0, 0);
    setRgb(cr, 0x222222);
    drawText(cr, s.label, lx + 38, ly, 0, 0.5);
    ly += 20;
  }
}

void draw(cairo_t* cr, const Plot& p) {
  const double H = p.height;
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const PlotFrame f = plotFrame(p);
  drawAxes(cr, p, f);
  // Labels.
  cairo_set_font_size(cr, 15);
  drawText(cr, p.xLabel, (f.left + f.right) / 2, H - 24, 0.5, 0);
  drawText(cr, p.yLabel, 18, (f.top + f.bottom) / 2, 0.5, 0, -kPi / 2);
  if (!p.title.empty()) {
    cairo_set_font_size(cr, 17);
    drawText(cr, p.title, (f.left + f.right) / 2, 14, 0.5, 0);
  }
  drawSeries(cr, p, f);
  drawLegend(cr, p, f);
}

}  // namespace

void writePlot(const fs::path& path, const Plot& plot) {
  writeDrawing(path, plot.width, plot.height, "plot", [&](cairo_t* cr) { draw(cr, plot); });
}

void setRgb(cairo_t* cr, uint32_t rgb, double alpha) {
  cairo_set_source_rgba(cr, ((rgb >> 16) & 0xff) / 255.0, ((rgb >> 8) & 0xff) / 255.0,
                        (rgb & 0xff) / 255.0, alpha);
}

void drawText(cairo_t* cr, const std::string& s, double x, double y, double ax, double ay,
              double angle) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -e.x_bearing - ax * e.width, -e.y_bearing - ay * e.height);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

void writeDrawing(const fs::path& path, int width, int height, const char* what,
                  const std::function<void(cairo_t*)>& draw) {
  const std::string ext = lowerExtension(path);
  if (ext != ".svg" && ext != ".png")
    fail("{}: a {} is written as .svg or .png, not '{}'", path.string(), what, ext);
  if (width < 100 || height < 100) fail("{}: {} too small", path.string(), what);
  AtomicOutput out(path);
  cairo_surface_t* surface = ext == ".svg"
                                 ? cairo_svg_surface_create(out.tempPath().c_str(), width, height)
                                 : cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  draw(cr);
  cairo_destroy(cr);
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (ext == ".png") status = cairo_surface_write_to_png(surface, out.tempPath().c_str());
  cairo_surface_finish(surface);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    fail("{}: cannot write {}: {}", path.string(), what, cairo_status_to_string(status));
  out.commit();
}

}  // namespace luxfield
