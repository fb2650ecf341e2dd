#include "luxfield/photometry/summary.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "luxfield/photometry/export.h"
#include "luxfield/util/error.h"
#include "luxfield/util/math.h"

namespace luxfield {
namespace {

constexpr double kToRad = kPi / 180;

// The beam and field angles in the plane through C = c and C = c + 180: the intensity along the
// signed angle t (t >= 0: gamma t on the c side; t < 0: gamma -t on the other), its maximum, and
// on each side the outermost angle where it is still at the fraction of that maximum (linear
// between samples 0.05 degrees apart). IES LM-63's and CIE's definition: the full angle between
// the two directions of 50 % (beam) or 10 % (field) of the maximum intensity in the plane; the
// outermost ones, so that a beam with a dark centre (a flashlight's ring) or a batwing is as wide
// as the light it spreads, not as one lobe.
PlaneAngles planeAngles(const IesProfile& p, double c) {
  constexpr double kStep = 0.05;
  const auto at = [&](double t) {
    return t >= 0 ? p.intensityAt(c, t) : p.intensityAt(c + 180, -t);
  };
  const int n = static_cast<int>(std::lround(180 / kStep));
  std::vector<double> v(2 * static_cast<size_t>(n) + 1);
  for (int i = -n; i <= n; ++i) v[static_cast<size_t>(i + n)] = at(i * kStep);
  const double peak = *std::max_element(v.begin(), v.end());
  PlaneAngles out;
  if (!(peak > 0)) return out;
  // From the plane's end on the side `dir` inwards, to the first sample at the level.
  const auto edge = [&](double fraction, int dir) {
    const double level = fraction * peak;
    const long last = static_cast<long>(v.size()) - 1;
    for (long k = 0; k <= last; ++k) {
      const long i = dir > 0 ? last - k : k;
      if (v[static_cast<size_t>(i)] < level) continue;
      if (k == 0) break;  // at the level at the plane's end
      const double a = v[static_cast<size_t>(i)], b = v[static_cast<size_t>(i + dir)];
      const double f = (a - level) / (a - b);
      return (static_cast<double>(i - n) + dir * f) * kStep;
    }
    return (dir > 0 ? n : -n) * kStep;
  };
  out.beamHigh = edge(0.5, 1);
  out.beamLow = edge(0.5, -1);
  out.beam = out.beamHigh - out.beamLow;
  out.field = edge(0.1, 1) - edge(0.1, -1);
  return out;
}

// The flux between gamma a and b (degrees) over the whole circle: the midpoint rule on 0.25 x 1
// degree cells of I sin(gamma).
double bandFlux(const IesProfile& p, double a, double b) {
  double sum = 0;
  const int ng = std::max(1, static_cast<int>(std::lround((b - a) / 0.25)));
  const double dg = (b - a) / ng;
  for (int i = 0; i < ng; ++i) {
    const double g = a + (i + 0.5) * dg;
    double ring = 0;
    for (int k = 0; k < 360; ++k) ring += p.intensityAt(k + 0.5, g);
    sum += ring * kToRad * std::sin(g * kToRad) * dg * kToRad;
  }
  return sum;
}

}  // namespace

PhotometricSummary photometricSummary(const IesProfile& p, double lampFlux) {
  if (p.photometricType != 1) fail("photometric summary: type C far fields only");
  PhotometricSummary s;
  s.flux = p.totalFlux();
  if (lampFlux > 0) s.lightOutputRatio = 100 * s.flux / lampFlux;
  for (size_t h = 0; h < p.horizontal.size(); ++h)
    for (size_t v = 0; v < p.vertical.size(); ++v) {
      const double cd = p.candela[h * p.vertical.size() + v] * p.scale();
      if (cd > s.maxIntensity) {
        s.maxIntensity = cd;
        s.maxC = p.horizontal[h];
        s.maxGamma = p.vertical[v];
      }
    }
  s.c0c180 = planeAngles(p, 0);
  s.c90c270 = planeAngles(p, 90);
  double total = 0;
  for (size_t z = 0; z < s.zonalFlux.size(); ++z)
    total += s.zonalFlux[z] =
        bandFlux(p, 10.0 * static_cast<double>(z), 10.0 * static_cast<double>(z + 1));
  double down = 0;
  for (size_t z = 0; z < 9; ++z) down += s.zonalFlux[z];
  s.downwardFraction = total > 0 ? 100 * down / total : 0;
  return s;
}

nlohmann::json PhotometricSummary::toJson() const {
  nlohmann::json j = {
      {"flux", flux},
      {"downwardFraction", downwardFraction},
      {"maxIntensity", {{"candela", maxIntensity}, {"c", maxC}, {"gamma", maxGamma}}},
      {"beamAngle", {{"C0-C180", c0c180.beam}, {"C90-C270", c90c270.beam}}},
      {"fieldAngle", {{"C0-C180", c0c180.field}, {"C90-C270", c90c270.field}}},
      {"zonalFlux", zonalFlux},
      {"zonalBandsDegrees", 10}};
  j["lightOutputRatio"] = lightOutputRatio ? nlohmann::json(*lightOutputRatio) : nlohmann::json();
  return j;
}

PhotometricSummary binnedSummary(const std::function<IesProfile(double)>& farField, uint64_t n,
                                 double* binDegrees) {
  PhotometricSummary s;
  for (const double step : {1.0, 2.0, 3.0, 5.0}) {
    s = photometricSummary(farField(step));
    if (binDegrees) *binDegrees = step;
    // The brightest bin's solid angle (the cap by the pole: a disc of half a step), and its share
    // of the n rays.
    const double r = step * kToRad, g = s.maxGamma * kToRad;
    const double solidAngle = s.maxGamma > 0 ? std::sin(g) * r * r : kPi * r * r / 4;
    if (s.flux > 0 && static_cast<double>(n) * s.maxIntensity * solidAngle / s.flux >= 100) break;
  }
  return s;
}

PhotometricSummary photometricSummaryOfRays(const RaySet& rays, double* binDegrees) {
  PhotometricSummary s = binnedSummary(
      [&](double step) {
        FarFieldSpec spec;
        spec.resolutionDeg = step;
        return farFieldIesOfRays(rays, spec);
      },
      rays.size(), binDegrees);
  const double scale = rays.header.radiantFluxFlag ? kPeakEfficacy : 1.0;
  s.zonalFlux.fill(0);
  for (size_t i = 0; i < rays.size(); ++i) {
    const double gamma = std::acos(std::clamp(rays.direction(i).z, -1.0, 1.0)) / kToRad;
    s.zonalFlux[std::min<size_t>(17, static_cast<size_t>(gamma / 10))] += scale * rays.flux(i);
  }
  double down = 0;
  s.flux = 0;
  for (size_t z = 0; z < s.zonalFlux.size(); ++z) {
    s.flux += s.zonalFlux[z];
    if (z < 9) down += s.zonalFlux[z];
  }
  s.downwardFraction = s.flux > 0 ? 100 * down / s.flux : 0;
  return s;
}

}  // namespace luxfield
