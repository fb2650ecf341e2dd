#include "luxfield/acquire/rays.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "luxfield/acquire/accuracy.h"
#include "luxfield/basis/dual.h"
#include "luxfield/util/error.h"
#include "luxfield/util/units.h"

namespace luxfield {
namespace {

double meanOf(const Color& s) { return (s[0] + s[1] + s[2]) / 3; }

// Window pixels across the slopes per grid step across the footprint (the automatic grid).
constexpr double kDirectional = 8;

}  // namespace

nlohmann::json RayImportPlan::toJson() const {
  const LightFieldGeometry& g = geometry;
  return {{"sourceSize", sourceSize},
          {"sourceZMax", sourceZMax},
          {"views", {g.Nu, g.Nv}},
          {"spacing", {g.du, g.dv}},
          {"zS", g.zS},
          {"d", g.d},
          {"window", {g.W, g.H}},
          {"pitch", {g.ds, g.dt}},
          {"slopes", {slopeX, slopeY}},
          {"rays", rays},
          {"totalFlux", totalFlux},
          {"backwardShare", backwardShare},
          {"steepShare", steepShare},
          {"raysPerCoefficient", raysPerCoefficient}};
}

namespace {

void checkRayImportOptions(const RayList& rays, const RayImportOptions& o) {
  if (rays.size() == 0) fail("import: the ray set has no rays");
  if (!(o.lost >= 0) || o.lost >= 0.5)
    failParameter("lost share", "must be in [0, 50%), got {}", o.lost);
  if (!(o.maxAngle > 0) || o.maxAngle >= 0.5 * 3.14159265358979323846)
    failParameter("max angle", "must be in (0, 90deg)");
  if (!(o.raysPerCoefficient > 0)) failParameter("rays per coefficient", "must be positive");
}

// The rays' start box, their flux (into plan.totalFlux), and the shares that go backward or
// steeper than maxSlope.
struct StartBox {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300, zMax = -1e300;
};

StartBox scanRays(const RayList& rays, double maxSlope, RayImportPlan& plan) {
  StartBox b;
  double total = 0, backward = 0, steep = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vec3& p = rays.origins[i];
    b.x0 = std::min(b.x0, p.x);
    b.x1 = std::max(b.x1, p.x);
    b.y0 = std::min(b.y0, p.y);
    b.y1 = std::max(b.y1, p.y);
    b.zMax = std::max(b.zMax, p.z);
    for (int c = 0; c < 3; ++c)
      plan.totalFlux[static_cast<size_t>(c)] += rays.flux[i][static_cast<size_t>(c)];
    const double f = meanOf(rays.flux[i]);
    total += f;
    const Vec3& w = rays.directions[i];
    if (!(w.z > 0))
      backward += f;
    else if (std::hypot(w.x, w.y) > maxSlope * w.z)
      steep += f;
  }
  if (!(total > 0)) fail("import: the ray set carries no flux");
  plan.backwardShare = backward / total;
  plan.steepShare = steep / total;
  if (!(total - backward - steep > 0))
    failParameter("max angle", "no ray goes forward within it of the +z axis");
  return b;
}

// Where the kept rays cross S (all but 0.1 % of their flux: steep rays from deep in a package
// spread far on S with little flux; the views' filters beyond still catch most of it) and the
// range of their slopes (all but a quarter of the lost share at each end).
struct Footprint {
  double u0, u1, v0, v1, sx0, sx1, sy0, sy1;
};

Footprint footprintOnS(const RayList& rays, double zS, double maxSlope, double lost) {
  std::vector<std::pair<double, double>> sx, sy, pu, pv;
  sx.reserve(rays.size());
  sy.reserve(rays.size());
  pu.reserve(rays.size());
  pv.reserve(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vec3& w = rays.directions[i];
    if (!(w.z > 0) || std::hypot(w.x, w.y) > maxSlope * w.z) continue;
    const Vec3& p = rays.origins[i];
    const double t = (zS - p.z) / w.z;
    const double u = p.x + w.x * t, v = p.y + w.y * t;
    const double f = meanOf(rays.flux[i]);
    pu.push_back({u, f});
    pv.push_back({v, f});
    sx.push_back({w.x / w.z, f});
    sy.push_back({w.y / w.z, f});
  }
  Footprint fp;
  std::tie(fp.sx0, fp.sx1) = weightedRange(sx, 0.25 * lost);
  std::tie(fp.sy0, fp.sy1) = weightedRange(sy, 0.25 * lost);
  std::tie(fp.u0, fp.u1) = weightedRange(pu, 5e-4);
  std::tie(fp.v0, fp.v1) = weightedRange(pv, 5e-4);
  return fp;
}

// The automatic grid: ns grid steps across the footprint and nd window pixels across the slopes
// (nd = kDirectional ns: a lamp's light varies faster in direction than over its small opening),
// as fine as the rays allow at raysPerCoefficient rays per coefficient: each ray reaches about
// support^2 views, one pixel in each, and a view's lit window is about all of it.
double automaticSteps(const RayList& rays, const RayImportPlan& plan, const RayImportOptions& o,
                      double fu, double fv, double support) {
  const double h = 0.5 * support - 0.5, fMax = std::max(fu, fv);
  const double budget = static_cast<double>(rays.size()) *
                        (1 - plan.backwardShare - plan.steepShare) * support * support /
                        o.raysPerCoefficient;
  double ns = 1;
  for (double n = 1; n <= 64; n += 0.25) {
    const double views = (n + 1 + 2 * h) * (n * std::min(fu, fv) / fMax + 1 + 2 * h);
    const double pixels =
        (kDirectional * n + 2 * h) * (kDirectional * n * std::min(plan.slopeX, plan.slopeY) /
                                          std::max(plan.slopeX, plan.slopeY) +
                                      2 * h);
    if (views * pixels > budget) break;
    ns = n;
  }
  return ns;
}

// The grid step and the views: asked for, or from the automatic steps across the footprint.
void spacingAndViews(LightFieldGeometry& g, const RayImportOptions& o, double fu, double fv,
                     double ns, double h) {
  const double fMax = std::max(fu, fv);
  double du = 0;
  if (o.spacing > 0) {
    // A grid step many times the footprint measures nothing (1000 m for a 2 mm LED ended in a
    // geometry error naming no option).
    if (o.spacing > 4 * fMax)
      failParameter("spacing",
                    "{:g} mm is more than 4 times the rays' footprint on S ({:g} mm across)",
                    1e3 * o.spacing, 1e3 * fMax);
    du = o.spacing;
  } else if (o.viewsX > 0)
    du = std::max(fu / std::max(1, o.viewsX - 1),
                  o.viewsY > 0 ? fv / std::max(1, o.viewsY - 1) : 0.0);
  else
    du = fMax / ns;
  g.du = g.dv = du;
  auto cover = [&](double f) {
    return 2 * static_cast<int>(std::ceil((0.5 * f + h * du) / du - 1e-9)) + 1;
  };
  g.Nu = o.viewsX > 0 ? o.viewsX : cover(fu);
  g.Nv = o.viewsY > 0 ? o.viewsY : o.viewsX > 0 ? o.viewsX : cover(fv);
}

// Directions: nd pixels across the wider slope range; M at the distance that makes a pixel one
// grid step (or, with a distance given, the pixel a whole fraction of the step); the windows.
void directionsAndWindows(LightFieldGeometry& g, const RayImportPlan& plan,
                          const RayImportOptions& o, double ns, double support) {
  const double du = g.du;
  const double sMax = std::max(plan.slopeX, plan.slopeY);
  const int nd = o.windowPixels > 0 ? o.windowPixels
                                    : std::max(4, static_cast<int>(std::lround(kDirectional * ns)));
  const double slopePitch = 2 * sMax / nd;
  if (o.distance > 0) {
    g.d = o.distance;
    const int k = std::max(1, static_cast<int>(std::lround(du / (slopePitch * g.d))));
    g.ds = g.dt = du / k;
  } else {
    g.d = du / slopePitch;
    g.ds = g.dt = du;
  }
  g.sw = g.sh = static_cast<int>(std::lround(du / g.ds));
  // In double until bounded: an absurd distance asks for billions of pixels (signed overflow as
  // int, found by UBSan); the bound keeps it a number validate() then refuses with its reason.
  const auto window = [&](double slope, double pitch) {
    const double half = std::ceil((g.d * slope + (0.5 * support) * du) / pitch);
    return 2 * static_cast<int>(std::min(half, double{1 << 24})) + 2;
  };
  g.W = window(plan.slopeX, g.ds);
  g.H = window(plan.slopeY, g.dt);
}

}  // namespace

RayImportPlan planRayImport(const RayList& rays, const RayImportOptions& o) {
  checkRayImportOptions(rays, o);
  RayImportPlan plan;
  plan.rays = static_cast<int64_t>(rays.size());
  const BasisPair pair = makeBasisPair(o.basis);
  const double support = pair.dualWidthInSteps();  // the dual's width in grid steps
  const double h = 0.5 * support - 0.5;            // views beyond the footprint, in steps
  const double maxSlope = std::tan(o.maxAngle);
  const StartBox box = scanRays(rays, maxSlope, plan);
  plan.sourceSize = std::max({box.x1 - box.x0, box.y1 - box.y0, 1e-6});
  plan.sourceZMax = box.zMax;
  LightFieldGeometry& g = plan.geometry;
  const double gap = o.gap >= 0 ? o.gap : 0.05 * plan.sourceSize;
  g.zS = box.zMax + gap;
  if (!(g.zS > 0))
    fail(
        "import: S would lie at z = {} (the rays start up to z = {} and the gap is {}): the front "
        "plane z = 0 "
        "must lie behind S; give a larger gap",
        formatLength(g.zS), formatLength(box.zMax), formatLength(gap));
  const Footprint fp = footprintOnS(rays, g.zS, maxSlope, o.lost);
  plan.slopeX = std::min(maxSlope, std::max(0.5 * (fp.sx1 - fp.sx0), 1e-3));
  plan.slopeY = std::min(maxSlope, std::max(0.5 * (fp.sy1 - fp.sy0), 1e-3));
  const double slopeCx = std::clamp(0.5 * (fp.sx0 + fp.sx1), -maxSlope, maxSlope);
  const double slopeCy = std::clamp(0.5 * (fp.sy0 + fp.sy1), -maxSlope, maxSlope);
  const double fu = std::max(fp.u1 - fp.u0, 1e-6), fv = std::max(fp.v1 - fp.v0, 1e-6);
  g.centre = {0.5 * (fp.u0 + fp.u1), 0.5 * (fp.v0 + fp.v1)};
  const double ns = automaticSteps(rays, plan, o, fu, fv, support);
  spacingAndViews(g, o, fu, fv, ns, h);
  directionsAndWindows(g, plan, o, ns, support);
  g.mCentre = {g.centre.x + slopeCx * g.d, g.centre.y + slopeCy * g.d};
  withContext("the geometry planned from the rays and the spacing, views and distance asked for",
              [&] { g.validate(); });
  const double coefficients = static_cast<double>(g.viewCount()) * g.W * g.H;
  plan.raysPerCoefficient = static_cast<double>(rays.size()) *
                            (1 - plan.backwardShare - plan.steepShare) * support * support /
                            coefficients;
  return plan;
}

// Only the rays the plan keeps: forward, within maxAngle of the axis (the parameterisation's
// limit; what it leaves out is reported as lost, not half-measured).
RayList keptRays(const RayList& rays, double maxAngle) {
  RayList kept;
  const double maxSlope = std::tan(maxAngle);
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vec3& w = rays.directions[i];
    if (!(w.z > 0) || std::hypot(w.x, w.y) > maxSlope * w.z) continue;
    kept.origins.push_back(rays.origins[i]);
    kept.directions.push_back(w);
    kept.flux.push_back(rays.flux[i]);
  }
  return kept;
}

LightField importRays(const RayList& rays, const RayImportPlan& plan,
                      const RayImportOptions& options, const std::string& unit,
                      const std::string& description, nlohmann::json provenance,
                      RayImportReport* report) {
  const auto start = std::chrono::steady_clock::now();
  SimulationSpec spec;
  spec.geometry = plan.geometry;
  spec.basis = options.basis;
  spec.prefilter = Prefilter::Dual;
  spec.idealFilter = true;
  spec.integrator = Integrator::Forward;
  const RayList kept = keptRays(rays, options.maxAngle);
  const MeasuredSlides parts = measureRays(kept, spec);
  std::vector<float> views(parts.positive.size());
  double largest = 0;
  for (const Color& f : kept.flux) largest = std::max({largest, f[0], f[1], f[2]});
  for (size_t i = 0; i < views.size(); ++i) {
    views[i] = static_cast<float>(parts.scalePositive * parts.positive[i] -
                                  parts.scaleNegative * parts.negative[i]);
    // Finite in, finite out: irradiance on M is flux over a pixel's area, which overflows a float
    // for rays of 1e30 W (the format stores float32).
    if (!std::isfinite(views[i]))
      fail(
          "the ray file's flux overflows the light field's float irradiance (its largest ray "
          "carries {:g} {}, on M's "
          "pixels of {}): scale the flux down",
          largest, unit == "lm/m^2" ? "lm" : "W", formatLength(plan.geometry.ds));
  }
  const BasisPair pair = makeBasisPair(options.basis);
  LightFieldInfo info;
  info.basis = options.basis;
  info.dualSpec = pair.dual.spec;
  info.prefilter = Prefilter::Dual;
  info.unit = unit;
  info.description = description;
  if (!provenance.is_object()) provenance = nlohmann::json::object();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  provenance["import"] = plan.toJson();
  provenance["import"]["relativeNoisePerViewPixel"] = parts.relativeError;
  provenance["import"]["seconds"] = seconds;
  provenance["import"]["lost"] = options.lost;
  provenance["import"]["maxAngle"] = options.maxAngle;
  info.provenance =
      provenance;  // the captured flux is the light field's own (Eq. 10, info's totalFlux)
  LightField out(plan.geometry, info, views);
  const auto captured = out.totalFlux();
  if (report) {
    report->seconds = seconds;
    report->relativeNoise = parts.relativeError;
    report->capturedFlux = {captured[0], captured[1], captured[2]};
  }
  return out;
}

RayProjection projectRays(const RayList& rays, const ProjectionSpec& p) {
  if (!(p.width > 0) || !(p.height > 0) || p.resX < 1 || p.resY < 1)
    fail("project: the plane needs a size and a resolution");
  RayProjection out;
  const int W = p.resX, H = p.resY;
  out.irradiance = Image(W, H, 3, 0.0f);
  out.counts = Image(W, H, 1, 0.0f);
  std::vector<double> sum(static_cast<size_t>(W) * H * 3, 0.0), sq(static_cast<size_t>(W) * H, 0.0);
  std::vector<int64_t> count(static_cast<size_t>(W) * H, 0);
  const double px = p.width / W, py = p.height / H, left = p.centre.x - 0.5 * p.width,
               top = p.centre.y + 0.5 * p.height;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vec3& o = rays.origins[i];
    const Vec3& w = rays.directions[i];
    if (!(w.z > 0) || o.z > p.distance) continue;
    const double t = (p.distance - o.z) / w.z;
    const double x = o.x + w.x * t, y = o.y + w.y * t;
    const double cx = std::floor((x - left) / px), cy = std::floor((top - y) / py);
    if (!(cx >= 0 && cx < W && cy >= 0 && cy < H)) continue;
    const size_t k = static_cast<size_t>(cy) * W + static_cast<size_t>(cx);
    for (int c = 0; c < 3; ++c) sum[k * 3 + c] += rays.flux[i][static_cast<size_t>(c)];
    const double f = meanOf(rays.flux[i]);
    sq[k] += f * f;
    ++count[k];
    ++out.raysOnPlane;
  }
  const double area = px * py;
  double num = 0, den = 0;
  std::vector<double> lit;
  for (size_t k = 0; k < count.size(); ++k) {
    for (int c = 0; c < 3; ++c)
      out.irradiance.data()[k * 3 + c] = static_cast<float>(sum[k * 3 + c] / area);
    out.counts.data()[k] = static_cast<float>(count[k]);
    const double m = (sum[k * 3] + sum[k * 3 + 1] + sum[k * 3 + 2]) / 3;
    num += sq[k];
    den += m * m;
    if (count[k] > 0) lit.push_back(static_cast<double>(count[k]));
  }
  out.relativeNoise = den > 0 ? std::sqrt(num / den) : 0;
  if (!lit.empty()) {
    std::sort(lit.begin(), lit.end());
    out.minRaysLit = lit.front();
    out.medianRaysLit = lit[lit.size() / 2];
  }
  return out;
}

RayComparison compareWithRays(const LightField& lf, const RayList& rays, double distance,
                              double sourceHalf, double halfAngle, double minRays) {
  RayComparison c;
  c.plane.distance = distance;
  c.plane.width = c.plane.height = 2 * (sourceHalf + distance * std::tan(halfAngle));
  RayProjection ref;
  for (const int res : {64, 48, 32, 24, 16, 12, 8, 6, 4}) {
    c.plane.resX = c.plane.resY = res;
    ref = projectRays(rays, c.plane);
    if (ref.minRaysLit >= minRays) break;
  }
  c.referenceNoise = ref.relativeNoise;
  c.minRaysLit = ref.minRaysLit;
  c.reference = std::move(ref.irradiance);
  c.measured = project(lf, c.plane);
  c.error = relativeRmseY(c.measured, c.reference);
  c.bound = std::sqrt(c.referenceNoise * c.referenceNoise + 0.03 * 0.03);
  return c;
}

}  // namespace luxfield
