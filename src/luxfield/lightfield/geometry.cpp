#include "luxfield/lightfield/geometry.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "luxfield/util/error.h"
#include "luxfield/util/units.h"

namespace luxfield {
namespace {

void checkLength(double v, const char* name, bool allowZero = false) {
  if (!std::isfinite(v) || (allowZero ? v < 0 : v <= 0) || v > 1e3)
    fail("geometry: {} must be a {} length of at most 1000 m, got {:g} m", name,
         allowZero ? "non-negative" : "positive", v);
}

}  // namespace

void LightFieldGeometry::validate() const {
  checkLength(zS, "zS (gap from the front plane to S)");
  checkLength(d, "d (distance S to M)");
  checkLength(du, "du (filter spacing)");
  checkLength(dv, "dv (filter spacing)");
  checkLength(ds, "ds (pixel pitch)");
  checkLength(dt, "dt (pixel pitch)");
  // Within 1,000 km of the axis (finite is not enough: rays built from 1e308 overflow).
  constexpr double kMaxCentre = 1e6;
  for (const double c : {centre.x, centre.y, mCentre.x, mCentre.y})
    if (!std::isfinite(c) || std::abs(c) > kMaxCentre)
      fail("geometry: view grid and M grid centres must be finite and within {:g} m, got {}",
           kMaxCentre, c);
  constexpr int kMaxViews = 4096, kMaxPixels = 1 << 16;
  if (Nu < 1 || Nv < 1 || Nu > kMaxViews || Nv > kMaxViews)
    fail("geometry: views must be between 1x1 and {}x{}, got {}x{}", kMaxViews, kMaxViews, Nu, Nv);
  if (W < 1 || H < 1 || W > kMaxPixels || H > kMaxPixels)
    fail("geometry: window must be between 1x1 and {}x{} pixels, got {}x{}", kMaxPixels, kMaxPixels,
         W, H);
  if (std::abs(sw) > kMaxPixels || std::abs(sh) > kMaxPixels)
    fail("geometry: window shift per step {}x{} pixels is absurd", sw, sh);
  const double total = static_cast<double>(viewCount()) * static_cast<double>(pixelsPerView());
  if (total > 4e9)
    fail("geometry: {}x{} views of {}x{} pixels is too large ({:.3g} pixels)", Nu, Nv, W, H, total);
}

int movingWindowShift(double gridStep, double pixelPitch, const std::string& axis) {
  const double ratio = gridStep / pixelPitch;
  const long n = std::lround(ratio);
  if (n >= 1 && std::abs(ratio - static_cast<double>(n)) <= 1e-6 * ratio)
    return static_cast<int>(n);
  const long lo = std::max(1L, static_cast<long>(std::floor(ratio))), hi = lo + 1;
  fail(
      "geometry: the window moves by grid step / pixel pitch = {} / {} = {:.6g} pixels per view "
      "along {}, which is not an integer; use pixel pitch {} ({} px) or {} ({} px), or grid step "
      "{} ({} px) or {} ({} px)",
      formatLength(gridStep), formatLength(pixelPitch), ratio, axis,
      formatLength(gridStep / static_cast<double>(lo)), lo,
      formatLength(gridStep / static_cast<double>(hi)), hi,
      formatLength(pixelPitch * static_cast<double>(lo)), lo,
      formatLength(pixelPitch * static_cast<double>(hi)), hi);
}

void setMovingWindow(LightFieldGeometry& g) {
  g.sw = movingWindowShift(g.du, g.ds, "s");
  g.sh = movingWindowShift(g.dv, g.dt, "t");
}

std::vector<std::string> snapPitchToGridStep(LightFieldGeometry& g, SnapKeeps keep) {
  std::vector<std::string> notes;
  for (auto [pitch, count, step, axis] :
       {std::tuple{&g.ds, &g.W, g.du, "s"}, std::tuple{&g.dt, &g.H, g.dv, "t"}}) {
    const double size = *pitch * *count, before = *pitch;
    const double n = std::max(1.0, std::round(step / *pitch));
    *pitch = step / n;
    if (keep == SnapKeeps::Window)
      *count = std::max(1, static_cast<int>(std::lround(size / *pitch)));
    if (keep == SnapKeeps::Window)
      notes.push_back(fmt::format("pitch along {} {} ({} pixels, window {})", axis,
                                  formatLength(*pitch), *count, formatLength(*pitch * *count)));
    else if (std::abs(*pitch - before) > 1e-12)
      notes.push_back(fmt::format("pixel pitch along {} {} -> {} ({:g} pixels per grid step)", axis,
                                  formatLength(before), formatLength(*pitch), n));
  }
  return notes;
}

TwoPlaneRay toTwoPlane(const LightFieldGeometry& g, Vec3 o, Vec3 w) {
  LUXFIELD_CHECK(w.z > 0);
  const double aS = (g.zS - o.z) / w.z, aM = (g.zS + g.d - o.z) / w.z;
  return {o.x + w.x * aS, o.y + w.y * aS, o.x + w.x * aM, o.y + w.y * aM};
}

}  // namespace luxfield
