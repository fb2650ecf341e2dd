#include "luxfield/acquire/simulate.h"
#include "luxfield/acquire/simulate_internal.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/projector_exact.h"
#include "luxfield/basis/filters.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"
#include "luxfield/util/rng.h"

namespace luxfield {

constexpr EnumNames<Integrator, 4> kIntegratorNames{"integrator",
                                                    {{{Integrator::Auto, "auto"},
                                                      {Integrator::Exact, "exact"},
                                                      {Integrator::MonteCarlo, "mc"},
                                                      {Integrator::Forward, "forward"}}}};
std::string toString(Integrator i) { return kIntegratorNames.name(i); }
Integrator parseIntegrator(const std::string& s) { return kIntegratorNames.parse(s); }

namespace {

using namespace detail;

// The 5 x 5 median (image/image.h) of one view of W x H RGB pixels, in place.
void median5x5(float* view, int W, int H) {
  Image img(W, H, 3);
  std::copy(view, view + img.data().size(), img.data().begin());
  const Image filtered = median5x5(img);
  std::copy(filtered.data().begin(), filtered.data().end(), view);
}

// The steps of measureSlides.

void checkSimulationSpec(const SimulationSpec& spec) {
  spec.geometry.validate();
  if (!(spec.accuracy > 0) || spec.accuracy > 1)
    failParameter("accuracy", "must be in (0, 1], got {}", spec.accuracy);
  if (spec.maxSamplesPerPixel < 16) failParameter("max samples per pixel", "at least 16");
  if (spec.noise.enabled && (spec.noise.bits < 1 || spec.noise.bits > 24))
    failParameter("bits", "must be in [1, 24]");
  if (spec.noise.median5x5 && spec.setup != Setup::B)
    failParameter("median filter", "the 5x5 median filter belongs to Setup B");
}

// The prefilter as the estimators see it: its support, the printed slides (made into `slides`)
// or the ideal dual, and its exact positive and negative integrals (for the control variate).
FilterModel filterModel(const SimulationSpec& spec, const BasisPair& pair,
                        std::optional<FilterSlides>& slides) {
  const LightFieldGeometry& g = spec.geometry;
  FilterModel filter{spec.prefilter, g.du, g.dv, 0, 0};
  if (spec.prefilter != Prefilter::Dual) {
    filter.halfU = 0.5 * g.du;
    filter.halfV = 0.5 * g.dv;
    filter.integralPos = g.du * g.dv;
    return filter;
  }
  const auto [lo, hi] = pair.dual.phiDual.support();
  filter.halfU = std::max(-lo, hi) * g.du;
  filter.halfV = std::max(-lo, hi) * g.dv;
  filter.dual = &pair.dual.phiDual;
  if (!spec.idealFilter) {
    if (std::abs(g.du - g.dv) > 1e-12 * g.du)
      failParameter("ideal filter",
                    "printed slides are square: use equal filter spacing or ideal filters");
    slides = makeFilterSlides(pair, {.dualWidth = (hi - lo) * g.du, .dpi = spec.printDpi});
    filter.slides = &*slides;
    const FilterSlides& fs = *filter.slides;
    double sp = 0, sn = 0;
    for (float v : fs.positive.data()) sp += v;
    for (float v : fs.negative.data()) sn += v;
    const double area = fs.pixelPitch * fs.pixelPitch;
    filter.integralPos = fs.scalePositive * sp * area;
    filter.integralNeg = fs.scaleNegative * sn * area;
    return filter;
  }
  // 1D positive and negative masses P, N: the 2D positive part is P^2 + N^2, the negative 2PN.
  double P = 0, N = 0;
  constexpr int kCells = 1 << 16;
  const double w = (hi - lo) / kCells;
  for (int i = 0; i < kCells; ++i) {
    const double v = pair.dual.phiDual(lo + (i + 0.5) * w) * w;
    (v > 0 ? P : N) += std::abs(v);
  }
  filter.integralPos = (P * P + N * N) * g.du * g.dv;
  filter.integralNeg = 2 * P * N * g.du * g.dv;
  return filter;
}

// Backward Monte Carlo's plan: whether to use the control variate and how many samples per
// pixel reach the target error, from a pilot on a subset of views with and without it.
struct MonteCarloPlan {
  bool controlVariate = false;
  int samples = 32;
};
MonteCarloPlan planMonteCarlo(const Simulator& sim, const SimulationSpec& spec) {
  const LightFieldGeometry& g = spec.geometry;
  const int pilotSamples = 32;
  const int viewStride = std::max(1, static_cast<int>(g.viewCount() / 40));
  std::mutex mutex;
  auto pilot = [&](bool cv) {
    double pilotVar = 0, pilotSq = 0;
    parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
      if (v % viewStride != 0) return;
      const int m = static_cast<int>(v % g.Nu), n = static_cast<int>(v / g.Nu);
      double var = 0, sq = 0;
      for (int j = 0; j < g.H; j += 2)
        for (int k = 0; k < g.W; k += 2) {
          const PixelEstimate e = sim.pixel(m, n, k, j, pilotSamples, cv);
          var += e.variance;
          const double mean = (e.pos[0] + e.pos[1] + e.pos[2] - e.neg[0] - e.neg[1] - e.neg[2]) / 3;
          sq += mean * mean;
        }
      std::lock_guard lock(mutex);
      pilotVar += var;
      pilotSq += sq;
    });
    return pilotSq > 0 ? std::sqrt(pilotVar / pilotSq) : 0.0;
  };
  const double errorPlain = pilot(false);
  const double errorCv = spec.prefilter == Prefilter::Pinhole ? errorPlain : pilot(true);
  MonteCarloPlan plan;
  // The control variate costs a second radiance query per sample: worth it below 1/sqrt(2).
  plan.controlVariate =
      spec.prefilter != Prefilter::Pinhole && errorCv < errorPlain / std::sqrt(2.0);
  const double pilotError = plan.controlVariate ? errorCv : errorPlain;
  plan.samples = pilotSamples;
  if (pilotError > spec.accuracy) {
    const double factor = (pilotError / spec.accuracy) * (pilotError / spec.accuracy);
    while (plan.samples < pilotSamples * factor &&
           plan.samples * kReplicates * 2 <= spec.maxSamplesPerPixel)
      plan.samples *= 2;
  }
  return plan;
}

// Every view, every pixel by backward Monte Carlo: the positive and negative parts measured
// separately.
MeasuredSlides measureMonteCarlo(const Simulator& sim, const SimulationSpec& spec,
                                 const FilterModel& filter,
                                 std::chrono::steady_clock::time_point start) {
  const LightFieldGeometry& g = spec.geometry;
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  const MonteCarloPlan plan = planMonteCarlo(sim, spec);
  std::vector<float> pos(g.viewCount() * W * H * 3), neg(pos.size());
  double totalVar = 0, totalSq = 0;
  std::mutex mutex;
  Progress progress(
      fmt::format("simulate setup {} ({})", toString(spec.setup), toString(spec.prefilter)),
      static_cast<int64_t>(g.viewCount()));
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
    const int m = static_cast<int>(v % g.Nu), n = static_cast<int>(v / g.Nu);
    double var = 0, sq = 0;
    for (int j = 0; j < g.H; ++j)
      for (int k = 0; k < g.W; ++k) {
        const PixelEstimate e = sim.pixel(m, n, k, j, plan.samples, plan.controlVariate);
        const size_t i =
            ((static_cast<size_t>(v) * H + static_cast<size_t>(j)) * W + static_cast<size_t>(k)) *
            3;
        for (int c = 0; c < 3; ++c) {
          pos[i + static_cast<size_t>(c)] = static_cast<float>(e.pos[c]);
          neg[i + static_cast<size_t>(c)] = static_cast<float>(e.neg[c]);
        }
        var += e.variance;
        const double mean = (e.pos[0] + e.pos[1] + e.pos[2] - e.neg[0] - e.neg[1] - e.neg[2]) / 3;
        sq += mean * mean;
      }
    {
      std::lock_guard lock(mutex);
      totalVar += var;
      totalSq += sq;
    }
    progress.advance();
  });
  progress.done();

  MeasuredSlides out = emptyMeasurement(spec, filter);
  const float invP = static_cast<float>(1 / out.scalePositive),
              invN = static_cast<float>(1 / out.scaleNegative);
  for (float& x : pos) x *= invP;
  for (float& x : neg) x *= invN;
  out.positive = std::move(pos);
  if (out.hasNegative)
    out.negative = std::move(neg);
  else
    out.negative.assign(out.positive.size(), 0.0f);
  out.relativeError = totalSq > 0 ? std::sqrt(totalVar / totalSq) : 0;
  out.samplesPerPixel = plan.samples * kReplicates;
  out.controlVariate = plan.controlVariate;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// The measurement of a luminaire model (lum) or of a fixed ray set (rays, forward splatting
// only), by the integrator the spec picks.
MeasuredSlides measureSlidesFrom(const Luminaire* lumPtr, const RayList* rays,
                                 const SimulationSpec& spec) {
  const auto start = std::chrono::steady_clock::now();
  checkSimulationSpec(spec);
  const BasisPair pair = makeBasisPair(spec.basis);
  std::optional<FilterSlides> slides;
  const FilterModel filter = filterModel(spec, pair, slides);
  if (rays) return measureForward(PhotonSource{nullptr, rays}, spec, filter, start);
  const Luminaire& lum = *lumPtr;
  const Simulator sim(lum, spec, filter);
  const auto* projector = dynamic_cast<const SlideProjector*>(&lum);
  if (spec.integrator == Integrator::Exact && !projector)
    failParameter(
        "integrator",
        "exact: only the slide projector has an exact integral (its thin lens makes Eq. 5 "
        "separable); use auto or mc for '{}'",
        lum.name());
  if (spec.integrator == Integrator::Forward)
    return measureForward(PhotonSource{&lum, nullptr}, spec, filter, start);
  if (projector && spec.integrator != Integrator::MonteCarlo)
    return measureExact(*projector, spec, pair, filter, sim, start);
  return measureMonteCarlo(sim, spec, filter, start);
}

}  // namespace

MeasuredSlides measureSlides(const Luminaire& lum, const SimulationSpec& spec) {
  return measureSlidesFrom(&lum, nullptr, spec);
}

MeasuredSlides measureRays(const RayList& rays, const SimulationSpec& spec) {
  LUXFIELD_CHECK(rays.origins.size() == rays.directions.size() &&
                 rays.origins.size() == rays.flux.size());
  if (spec.prefilter == Prefilter::Pinhole)
    fail("import: a pinhole has no area for rays to pass through");
  return measureSlidesFrom(nullptr, &rays, spec);
}

namespace {

// Setup B: the screen's radiance as the camera records it (albedo / pi, natural cos^4
// vignetting) per unit irradiance at window pixel (k, j); 1 in setup A.
double cameraFactor(const SimulationSpec& spec, size_t j, size_t k) {
  const LightFieldGeometry& g = spec.geometry;
  if (spec.setup != Setup::B) return 1.0;
  const double x = (static_cast<double>(k) + 0.5 - 0.5 * g.W) * g.ds,
               y = (static_cast<double>(j) + 0.5 - 0.5 * g.H) * g.dt;
  const double c =
      spec.cameraDistance / std::sqrt(x * x + y * y + spec.cameraDistance * spec.cameraDistance);
  return spec.screenAlbedo / kPi * c * c * c * c;
}

// Sensor noise on a slide's views: shot noise, dark current (subtracted by a dark frame), read
// noise, ADC; setup B's 5 x 5 median where asked.
void addSensorNoise(const SimulationSpec& spec, std::vector<float>& part, uint64_t partSeed) {
  const LightFieldGeometry& g = spec.geometry;
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  const NoiseSpec& ns = spec.noise;
  float peak = 0;
  for (float x : part) peak = std::max(peak, x);
  if (!(peak > 0)) return;
  const double gain = 0.8 * ns.fullWell / peak;  // electrons per unit
  const double levels = std::ldexp(1.0, ns.bits) - 1;
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
    Rng rng(partSeed, static_cast<uint64_t>(v));
    float* view = &part[static_cast<size_t>(v) * W * H * 3];
    for (size_t i = 0; i < W * H * 3; ++i) {
      const double electrons = view[i] * gain + ns.darkCurrent;
      double raw = electrons + std::sqrt(electrons) * rng.normal() + ns.readNoise * rng.normal();
      raw = std::clamp(raw, 0.0, ns.fullWell);
      const double adc = std::round(raw / ns.fullWell * levels) * ns.fullWell / levels;
      view[i] = static_cast<float>((adc - ns.darkCurrent) / gain);
    }
    if (ns.median5x5) median5x5(view, g.W, g.H);
  });
}

// The simulated light field's header: what was measured, how, and with what error.
LightFieldInfo simulatedInfo(const Luminaire& lum, const SimulationSpec& spec,
                             const MeasuredSlides& parts, int samples, double error,
                             double seconds) {
  const BasisPair pair = makeBasisPair(spec.basis);
  const bool controlVariate = parts.controlVariate;
  LightFieldInfo info;
  info.basis = spec.basis;
  info.dualSpec = pair.dual.spec;
  info.prefilter = spec.prefilter;
  info.unit = "W/m^2";
  info.description = fmt::format("{} measured in setup {} with the {} prefilter (simulated)",
                                 lum.name(), toString(spec.setup), toString(spec.prefilter));
  info.provenance = {
      {"luminaire", lum.name()},
      {"luminaireParameters", lum.parameters()},
      {"simulator",
       {{"setup", toString(spec.setup)},
        {"prefilter", toString(spec.prefilter)},
        {"printedSlides", spec.prefilter == Prefilter::Dual && !spec.idealFilter},
        {"printDpi", spec.printDpi},
        {"integrator", parts.exact         ? "exact"
                       : parts.photons > 0 ? "forward"
                                           : "mc"},
        {"photons", parts.photons},
        {"pixelSplit", parts.pixelSplit},
        {"samplesPerPixel", parts.exact ? 0 : samples * kReplicates},
        {"controlVariate", controlVariate},
        {parts.exact ? "integralRelativeError" : "samplingRelativeRmse", error},
        {"seed", spec.seed},
        {"noise", spec.noise.enabled},
        {"seconds", seconds},
        {"spec", simulationSpecToJson(spec)}}},
  };
  return info;
}

}  // namespace

LightField simulate(const Luminaire& lum, const SimulationSpec& spec, SimulationReport* report) {
  const auto start = std::chrono::steady_clock::now();
  MeasuredSlides parts = measureSlides(lum, spec);
  const LightFieldGeometry& g = spec.geometry;
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  std::vector<float>& pos = parts.positive;
  std::vector<float>& neg = parts.negative;
  {
    const float sp = static_cast<float>(parts.scalePositive),
                sn = static_cast<float>(parts.scaleNegative);
    for (float& x : pos) x *= sp;
    for (float& x : neg) x *= sn;
  }
  const int samples = parts.samplesPerPixel / kReplicates;

  // 3. Setup B: what the camera records of the screen, noise on that signal, then the
  //    calibration back to irradiance on M.
  for (std::vector<float>* part : {&pos, &neg})
    for (size_t v = 0; v < g.viewCount(); ++v)
      for (size_t j = 0; j < H; ++j)
        for (size_t k = 0; k < W; ++k)
          for (size_t c = 0; c < 3; ++c) {
            float& x = (*part)[((v * H + j) * W + k) * 3 + c];
            x = static_cast<float>(x * cameraFactor(spec, j, k));
          }
  // 4. Sensor noise.
  if (spec.noise.enabled) {
    addSensorNoise(spec, pos, spec.seed ^ 0x9051ULL);
    addSensorNoise(spec, neg, spec.seed ^ 0x4e6ULL);
  }

  // 5. Calibration (Setup B) and the software correction: E = sP E+ - sN E- (the scale factors
  //    are already in pos and neg).
  std::vector<float> views(pos.size());
  for (size_t v = 0; v < g.viewCount(); ++v)
    for (size_t j = 0; j < H; ++j)
      for (size_t k = 0; k < W; ++k)
        for (size_t c = 0; c < 3; ++c) {
          const size_t i = ((v * H + j) * W + k) * 3 + c;
          views[i] =
              static_cast<float>((static_cast<double>(pos[i]) - neg[i]) / cameraFactor(spec, j, k));
        }

  const double error = parts.relativeError;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report)
    *report = {error,
               parts.exact ? 0 : samples * kReplicates,
               seconds,
               parts.exact,
               parts.checkDifference,
               parts.checkNoise,
               parts.checkPixels,
               parts.pixelSplit,
               parts.photons};
  return LightField(g, simulatedInfo(lum, spec, parts, samples, error, seconds), views);
}

}  // namespace luxfield
