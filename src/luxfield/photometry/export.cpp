#include "luxfield/photometry/export.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <mutex>

#include <fmt/format.h>

#include "luxfield/util/error.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"
#include "luxfield/util/rng.h"

namespace luxfield {

namespace {

std::string isoNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S+00:00", &tm);
  return buf;
}

bool simulated(const LightField& lf) {
  return lf.info().provenance.contains("simulator") || lf.info().provenance.contains("generator");
}

constexpr int64_t kBlock = 1 << 16;

}  // namespace

RaySet emitRays(const EmissionSampler& sampler, const RayExport& options) {
  if (options.count == 0) failParameter("count", "must be at least 1");
  if (options.count > (uint64_t{1} << 31))
    failParameter("count", "{} is more than 2^31 rays", options.count);
  const LightField& lf = sampler.lightField();
  const LightFieldGeometry& g = lf.geometry();
  // A light field that emits nothing has no rays to give (they would have no direction).
  if (!(sampler.proposalFlux() > 0))
    fail("rays: {} emits no light (no positive coefficient): there are no rays to write",
         options.source.empty() ? std::string("the light field") : options.source);
  RaySet rays;
  Tm25Header& h = rays.header;
  h.creationMethod = simulated(lf) ? 0 : 1;
  h.rayCount = options.count;
  h.dateTime = isoNow();
  h.description[0] =
      lf.info().description.empty() ? std::string("luxfield light field") : lf.info().description;
  h.description[2] = "luxfield light field (Goesele et al. 2003 two-plane basis representation)";
  h.description[3] = "luxfield 0.1.0 (luxfield rays)";
  h.description[7] =
      fmt::format("basis {}, {} x {} views, {} x {} pixels; rays start on the sampling plane S",
                  lf.info().basis, g.Nu, g.Nv, g.W, g.H);
  h.additionalText = fmt::format(
      "Rays start on the sampling plane S at z = {} mm of the luminaire frame (z = emission axis). "
      "Source: {}. "
      "Sampler: {} cell sampling, {} lookup, seed {}. Radiant flux per ray = mean of R, G, B (unit "
      "of E: {}).",
      g.zS * 1e3, options.source.empty() ? "(in memory)" : options.source,
      toString(sampler.options().cell), toString(sampler.options().lookup), options.seed,
      lf.info().unit);
  const size_t items = static_cast<size_t>(h.itemsPerRay());
  rays.data.resize(options.count * items);
  const auto n = static_cast<int64_t>(options.count);
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> blockFlux(static_cast<size_t>(blocks), 0.0);
  Progress progress("rays", blocks);
  parallelFor(0, blocks, [&](int64_t b) {
    Rng rng(options.seed, static_cast<uint64_t>(b));
    double sum = 0;
    const int64_t first = b * kBlock, last = std::min(n, (b + 1) * kBlock);
    thread_local std::vector<Uniform4> u;
    thread_local std::vector<EmissionSample> emitted;
    u.resize(static_cast<size_t>(last - first));
    emitted.resize(u.size());
    for (Uniform4& x : u) x = {rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()};
    sampler.sample(u, emitted);  // in one batch
    for (int64_t i = first; i < last; ++i) {
      const EmissionSample& e = emitted[static_cast<size_t>(i - first)];
      float* r = &rays.data[static_cast<size_t>(i) * items];
      r[0] = static_cast<float>(e.origin.x * 1e3);
      r[1] = static_cast<float>(e.origin.y * 1e3);
      r[2] = static_cast<float>(e.origin.z * 1e3);
      r[3] = static_cast<float>(e.direction.x);
      r[4] = static_cast<float>(e.direction.y);
      r[5] = static_cast<float>(e.direction.z);
      const double flux = (e.power[0] + e.power[1] + e.power[2]) / 3 / static_cast<double>(n);
      r[6] = static_cast<float>(flux);
      sum += flux;
    }
    blockFlux[static_cast<size_t>(b)] = sum;
    progress.advance();
  });
  progress.done();
  double total = 0;
  for (double f : blockFlux) total += f;
  // The ray file carries the measured flux exactly (what photometric software trusts first): the
  // photons' sum, an estimate of it, is scaled onto the Eq. 10 flux (mean of R, G, B).
  const auto eq10 = lf.totalFlux();
  const double target = (eq10[0] + eq10[1] + eq10[2]) / 3;
  if (total > 0 && target > 0) {
    const double k = target / total;
    for (size_t i = 0; i < options.count; ++i)
      rays.data[i * items + 6] = static_cast<float>(rays.data[i * items + 6] * k);
    total = 0;
    for (size_t i = 0; i < options.count; ++i) total += rays.data[i * items + 6];
  }
  h.radiantFlux = static_cast<float>(total);
  return rays;
}

namespace {

// The LM-63 type C profile of direction bins (vertical i covers [gamma_i - res/2, gamma_i + res/2]
// within [0, 90], i = 0 the cap; nv x hb bins of flux), candela = scale * flux / solid angle.
IesProfile profileOfBins(const std::vector<double>& bins, double res, double scale,
                         std::vector<std::pair<std::string, std::string>> keywords, double length,
                         double width) {
  constexpr double kDeg = kPi / 180;
  const int nv = static_cast<int>(std::round(90 / res)) + 1,
            nh = static_cast<int>(std::round(360 / res)) + 1;
  const int hb = nh - 1;
  IesProfile p;
  p.version = "IES:LM-63-2019";
  p.keywords = std::move(keywords);
  p.lumensPerLamp = -1;
  p.multiplier = 1;
  p.photometricType = 1;
  p.unitsType = 2;
  p.length = length;  // along C0-C180 (x)
  p.width = width;    // along C90-C270 (y)
  p.height = 0;
  p.ballastFactor = 1;
  p.futureUse = 1.00001;  // LM-63-2019 file generation type: undefined
  p.inputWatts = 0;
  for (int i = 0; i < nv; ++i) p.vertical.push_back(i * res);
  for (int j = 0; j < nh; ++j) p.horizontal.push_back(j * res);
  p.candela.assign(static_cast<size_t>(nv) * nh, 0.0);
  for (int i = 0; i < nv; ++i) {
    const double g0 = std::max(0.0, (i - 0.5) * res) * kDeg,
                 g1 = std::min(90.0, (i + 0.5) * res) * kDeg;
    const double band = std::cos(g0) - std::cos(g1);
    for (int j = 0; j < nh; ++j) {
      const double flux =
          i == 0 ? bins[0] : bins[static_cast<size_t>(i) * hb + static_cast<size_t>(j % hb)];
      const double omega = i == 0 ? 2 * kPi * band : band * res * kDeg;
      p.candela[static_cast<size_t>(j) * nv + static_cast<size_t>(i)] =
          std::max(0.0, scale * flux / omega);
    }
  }
  return p;
}

// The bin of a direction (z > 0 hemisphere; gamma beyond 90 degrees is not binned): -1 outside.
int farFieldBin(const Vec3& w, double res) {
  constexpr double kDeg = kPi / 180;
  const int nv = static_cast<int>(std::round(90 / res)) + 1,
            hb = static_cast<int>(std::round(360 / res));
  const double gamma = std::acos(std::clamp(w.z, -1.0, 1.0)) / kDeg;
  if (gamma > 90 + 0.5 * res) return -1;
  const int vi = std::min(nv - 1, static_cast<int>(std::floor(gamma / res + 0.5)));
  double c = std::atan2(w.y, w.x) / kDeg;
  if (c < 0) c += 360;
  const int hi = vi == 0 ? 0 : static_cast<int>(std::floor(c / res + 0.5)) % hb;
  return vi * hb + hi;
}

void checkFarFieldResolution(double res) {
  // 0.1 deg is finer than any published photometry (LM-63 files use 0.5 to 5 deg) and keeps
  // the 901 x 3600 bins a few MB; finer steps would allocate without bound.
  if (!(res >= 0.1))
    failParameter("angular resolution", "{} deg is finer than 0.1 deg (the finest allowed)", res);
  if (res > 45 || std::abs(90 / res - std::round(90 / res)) > 1e-9)
    failParameter("angular resolution", "{} deg must divide 90 degrees", res);
}

}  // namespace

IesProfile farFieldIes(const EmissionSampler& sampler, const FarFieldSpec& spec) {
  const double res = spec.resolutionDeg;
  checkFarFieldResolution(res);
  if (spec.rays < 1000) failParameter("rays", "{} is too few (at least 1000)", spec.rays);
  if (spec.rays > kMaxStreamedPhotons)
    failParameter("rays", "{} is more than {} (2^36, hours of work)", spec.rays,
                  kMaxStreamedPhotons);
  if (spec.luminousFlux < 0) failParameter("luminous flux", "must be positive");
  const LightField& lf = sampler.lightField();
  const LightFieldGeometry& g = lf.geometry();
  const int nv = static_cast<int>(std::round(90 / res)) + 1,
            nh = static_cast<int>(std::round(360 / res)) + 1;
  const int hb = nh - 1;  // distinct horizontal bins (360 repeats 0)
  // Bins: vertical i covers [gamma_i - res/2, gamma_i + res/2] within [0, 90]; i = 0 is the cap.
  std::vector<double> bins(static_cast<size_t>(nv) * hb, 0.0);
  std::mutex mutex;
  const auto n = static_cast<int64_t>(spec.rays);
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  double totalY = 0;
  Progress progress("far field", blocks);
  parallelFor(0, blocks, [&](int64_t b) {
    std::vector<double> local(bins.size(), 0.0);
    double y = 0;
    const R4Sequence seq(mixBits(spec.seed * 0x9e3779b97f4a7c15ULL));
    const int64_t first = b * kBlock, last = std::min(n, (b + 1) * kBlock);
    thread_local std::vector<Uniform4> u;
    thread_local std::vector<EmissionSample> emitted;
    u.resize(static_cast<size_t>(last - first));
    emitted.resize(u.size());
    for (int64_t i = first; i < last; ++i)
      u[static_cast<size_t>(i - first)] = {seq(i, 0), seq(i, 1), seq(i, 2), seq(i, 3)};
    sampler.sample(u, emitted);  // in one batch
    for (int64_t i = first; i < last; ++i) {
      const EmissionSample& e = emitted[static_cast<size_t>(i - first)];
      // The signed reconstruction's power: a far field is an integral of the light field, clamped
      // after integration (bins with net negative light are 0), as projections are.
      const double Y =
          luminance(e.signedPower[0], e.signedPower[1], e.signedPower[2]) / static_cast<double>(n);
      if (Y == 0) continue;
      const int bin = farFieldBin(e.direction, res);
      if (bin < 0) continue;
      local[static_cast<size_t>(bin)] += Y;
      y += Y;
    }
    std::lock_guard lock(mutex);
    for (size_t k = 0; k < bins.size(); ++k) bins[k] += local[k];
    totalY += y;
    progress.advance();
  });
  progress.done();
  if (!(totalY > 0)) fail("ies: the light field emits no light");
  // W/m^2 is radiometric (683 lm/W on Y); lx and lm/m^2 are photometric already; any other unit
  // (e.g. "relative") is written as is.
  const bool radiometric = lf.info().unit == "W/m^2";
  const double scale = spec.luminousFlux > 0 ? spec.luminousFlux / totalY
                       : radiometric         ? kPeakEfficacy
                                             : 1.0;
  const auto [lo, hi] = lf.basis().primal.support();
  IesProfile p = profileOfBins(
      bins, res, scale,
      {{"TEST", spec.source.empty() ? "luxfield far field"
                                    : fmt::format("luxfield far field of {}", spec.source)},
       {"TESTLAB", "luxfield (computed from a measured light field)"},
       {"ISSUEDATE", isoNow().substr(0, 10)},
       {"MANUFAC", "luxfield"},
       {"LUMINAIRE",
        lf.info().description.empty() ? std::string("light field") : lf.info().description},
       {"FILEGENINFO",
        fmt::format("far field of a two-plane light field ({} basis, {} x {} views), {} rays, "
                    "bins of {} deg; {}",
                    lf.info().basis, g.Nu, g.Nv, spec.rays, res,
                    spec.luminousFlux > 0 ? fmt::format("scaled to {} lm", spec.luminousFlux)
                    : radiometric
                        ? std::string("683 lm/W on the luminance Y")
                        : fmt::format("unit of E: {}, written unscaled", lf.info().unit))},
       {"_LUXFIELD_CENTRE", fmt::format("{} {} {}", g.centre.x, g.centre.y, g.zS)}},
      (g.Nu - 1 + hi - lo) * g.du, (g.Nv - 1 + hi - lo) * g.dv);
  return p;
}

IesProfile farFieldIesOfRays(const RaySet& rays, const FarFieldSpec& spec) {
  const double res = spec.resolutionDeg;
  checkFarFieldResolution(res);
  if (spec.luminousFlux < 0) failParameter("luminous flux", "must be positive");
  const int nv = static_cast<int>(std::round(90 / res)) + 1,
            hb = static_cast<int>(std::round(360 / res));
  std::vector<double> bins(static_cast<size_t>(nv) * hb, 0.0);
  double total = 0;
  Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vec3 p = rays.position(i);
    lo = Vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
    hi = Vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
    const int bin = farFieldBin(rays.direction(i), res);
    if (bin < 0) continue;
    bins[static_cast<size_t>(bin)] += rays.flux(i);
    total += rays.flux(i);
  }
  if (!(total > 0)) fail("ies: the ray file sends no light into the +z hemisphere");
  const bool radiometric = rays.header.radiantFluxFlag;
  const double scale = spec.luminousFlux > 0 ? spec.luminousFlux / total
                       : radiometric         ? kPeakEfficacy
                                             : 1.0;
  const Tm25Header& h = rays.header;
  return profileOfBins(
      bins, res, scale,
      {{"TEST", spec.source.empty() ? "luxfield far field of a ray file"
                                    : fmt::format("luxfield far field of {}", spec.source)},
       {"TESTLAB", "luxfield (the rays binned by direction)"},
       {"ISSUEDATE", isoNow().substr(0, 10)},
       {"MANUFAC", h.description[1].empty() ? std::string("unknown") : h.description[1]},
       {"LUMINAIRE", h.description[0].empty() ? std::string("TM-25 ray set") : h.description[0]},
       {"FILEGENINFO",
        fmt::format("far field of a TM-25 ray set ({} rays), bins of {} deg; {}", rays.size(), res,
                    spec.luminousFlux > 0 ? fmt::format("scaled to {} lm", spec.luminousFlux)
                    : radiometric         ? std::string("683 lm/W on the radiant flux")
                                          : std::string("luminous flux as in the file"))},
       {"_LUXFIELD_CENTRE",
        fmt::format("{} {} {}", 0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), 0.5 * (lo.z + hi.z))}},
      hi.x - lo.x, hi.y - lo.y);
}

}  // namespace luxfield
