#include "luxfield/acquire/simulate.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <atomic>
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

constexpr EnumNames<Integrator, 4> kIntegratorNames{
    "integrator",
    {{{Integrator::Auto, "auto"}, {Integrator::Exact, "exact"}, {Integrator::MonteCarlo, "mc"}, {Integrator::Forward, "forward"}}}};
std::string toString(Integrator i) { return kIntegratorNames.name(i); }
Integrator parseIntegrator(const std::string& s) { return kIntegratorNames.parse(s); }

namespace {

constexpr int kReplicates = 4;

// The transmittance of one view's filter, centred at the origin (metres): positive and negative
// parts with their scale factors, T = pos - neg.
struct FilterModel {
  Prefilter kind;
  double du, dv, halfU, halfV;
  const PiecewisePolynomial* dual = nullptr;  // ideal dual
  const FilterSlides* slides = nullptr;        // printed dual
  double integralPos = 0, integralNeg = 0;     // of pos and neg over the filter, m^2

  void eval(double x, double y, double& pos, double& neg) const {
    pos = neg = 0;
    if (std::abs(x) >= halfU || std::abs(y) >= halfV) return;
    if (kind == Prefilter::Box) {
      pos = 1;
      return;
    }
    if (slides) {
      const double w = slides->dualWidth, p = slides->pixelPitch;
      const int c = std::min(slides->side - 1, static_cast<int>((x + w / 2) / p));
      const int r = std::min(slides->side - 1, static_cast<int>((w / 2 - y) / p));
      pos = slides->scalePositive * slides->positive.at(c, r);
      neg = slides->scaleNegative * slides->negative.at(c, r);
      return;
    }
    const double t = (*dual)(x / du) * (*dual)(y / dv);
    if (t >= 0) pos = t;
    else neg = -t;
  }
};

// Importance sampling of one filter axis (grid units, [-h, h]): a piecewise-constant density
// proportional to |phiDual| mixed with 5 % uniform (so printed pixels where the ideal dual is 0
// are still reached), tabulated on 4096 cells and inverted exactly.
struct AxisSampler {
  double h = 0;
  std::vector<double> cdf, density;  // per cell; density in 1 / grid unit
  void build(const PiecewisePolynomial* dual, double halfWidth) {
    h = halfWidth;
    constexpr int kCells = 4096;
    const double w = 2 * h / kCells;
    density.assign(kCells, 0.0);
    cdf.assign(kCells + 1, 0.0);
    double total = 0;
    for (int i = 0; i < kCells; ++i) {
      const double x = -h + (i + 0.5) * w;
      density[static_cast<size_t>(i)] = dual ? std::abs((*dual)(x)) : 1.0;
      total += density[static_cast<size_t>(i)] * w;
    }
    for (int i = 0; i < kCells; ++i) {
      double& d = density[static_cast<size_t>(i)];
      d = 0.95 * d / total + 0.05 / (2 * h);
      cdf[static_cast<size_t>(i) + 1] = cdf[static_cast<size_t>(i)] + d * w;
    }
  }
  // x in [-h, h] from u in [0, 1), with its density.
  double sample(double u, double& pdf) const {
    const double target = u * cdf.back();
    const auto it = std::upper_bound(cdf.begin(), cdf.end(), target);
    const size_t i = std::min(density.size() - 1, static_cast<size_t>(std::max<long>(0, it - cdf.begin() - 1)));
    const double w = 2 * h / static_cast<double>(density.size());
    pdf = density[i];
    return -h + (static_cast<double>(i) + (target - cdf[i]) / (density[i] * w)) * w;
  }
};

struct PixelEstimate {
  double pos[3], neg[3];
  double variance;  // of the combined estimate's channel mean
};

class Simulator {
 public:
  Simulator(const Luminaire& lum, const SimulationSpec& spec, const FilterModel& filter)
      : lum_(lum), s_(spec), g_(spec.geometry), f_(filter) {
    if (filter.kind == Prefilter::Dual) {
      axisU_.build(filter.dual, filter.halfU / filter.du);
      axisV_.build(filter.dual, filter.halfV / filter.dv);
    }
  }

  // With the control variate, each sample also evaluates the ray from the filter centre to the
  // same sensor point, whose filter integral is known exactly:
  //   E = I T f(centre) + integral T (f - f(centre)):  no variance when f is constant over the filter.
  PixelEstimate pixel(int m, int n, int k, int j, int samples, bool controlVariate) const {
    const double um = g_.uView(m), vn = g_.vView(n);
    const double sk = g_.s0() + (g_.offsetS(m) + k) * g_.ds, tj = g_.t0() + (g_.offsetT(n) + j) * g_.dt;
    const double d = g_.d, d2 = d * d;
    const uint64_t id = ((static_cast<uint64_t>(n) * g_.Nu + m) * g_.H + j) * g_.W + k;
    PixelEstimate e{};
    double repMean[kReplicates];
    const double filterArea = 4 * f_.halfU * f_.halfV;
    const bool importance = f_.kind == Prefilter::Dual;
    for (int rep = 0; rep < kReplicates; ++rep) {
      const R4Sequence seq(mixBits(s_.seed ^ mixBits(id * kReplicates + static_cast<uint64_t>(rep))));
      double pos[3] = {0, 0, 0}, neg[3] = {0, 0, 0};
      for (int i = 0; i < samples; ++i) {
        const double s = sk + seq(i, 0) * g_.ds;
        const double t = tj + seq(i, 1) * g_.dt;
        double u = um, v = vn, wp = g_.du * g_.dv, wn = 0;  // pinhole: a point, scaled by du dv
        if (f_.kind != Prefilter::Pinhole) {
          double x, y, invPdf = filterArea;
          if (importance) {  // samples where the dual is large (metres: density / du)
            double px = 0, py = 0;
            x = axisU_.sample(seq(i, 2), px) * g_.du;
            y = axisV_.sample(seq(i, 3), py) * g_.dv;
            invPdf = g_.du * g_.dv / (px * py);
          } else {
            x = (2 * seq(i, 2) - 1) * f_.halfU;
            y = (2 * seq(i, 3) - 1) * f_.halfV;
          }
          f_.eval(x, y, wp, wn);
          wp *= invPdf;
          wn *= invPdf;
          u = um + x;
          v = vn + y;
        }
        Color L{0, 0, 0};
        double geo = 0;
        if (wp != 0 || wn != 0) {
          const Vec3 dir(s - u, t - v, d);
          const double R2 = dot(dir, dir);
          L = lum_.radiance({u, v, g_.zS}, dir / std::sqrt(R2));
          geo = d2 / (R2 * R2);  // Eq. 5: cos^2 / R^2
        }
        if (controlVariate) {
          const Vec3 dir(s - um, t - vn, d);
          const double R2 = dot(dir, dir);
          const Color Lc = lum_.radiance({um, vn, g_.zS}, dir / std::sqrt(R2));
          const double geoC = d2 / (R2 * R2);
          for (int c = 0; c < 3; ++c) {
            const double fc = geoC * Lc[static_cast<size_t>(c)];
            pos[c] += f_.integralPos * fc - wp * fc;
            neg[c] += f_.integralNeg * fc - wn * fc;
          }
        }
        for (int c = 0; c < 3; ++c) {
          pos[c] += wp * geo * L[static_cast<size_t>(c)];
          neg[c] += wn * geo * L[static_cast<size_t>(c)];
        }
      }
      double sum = 0;
      for (int c = 0; c < 3; ++c) {
        e.pos[c] += pos[c] / samples / kReplicates;
        e.neg[c] += neg[c] / samples / kReplicates;
        sum += (pos[c] - neg[c]) / samples;
      }
      repMean[rep] = sum / 3;
    }
    double mean = 0, m2 = 0;
    for (double x : repMean) {
      mean += x / kReplicates;
      m2 += x * x / kReplicates;
    }
    e.variance = std::max(0.0, m2 - mean * mean) / (kReplicates - 1);
    return e;
  }

 private:
  const Luminaire& lum_;
  const SimulationSpec& s_;
  const LightFieldGeometry& g_;
  const FilterModel& f_;
  AxisSampler axisU_, axisV_;
};

// The 5 x 5 median (image/image.h) of one view of W x H RGB pixels, in place.
void median5x5(float* view, int W, int H) {
  Image img(W, H, 3);
  std::copy(view, view + img.data().size(), img.data().begin());
  const Image filtered = median5x5(img);
  std::copy(filtered.data().begin(), filtered.data().end(), view);
}

// The exact integral for the slide projector, with two checks on a sample of pixels: the same
// integral with every pixel split 4 x 4 finer (what the per-pixel approximations cost, see
// projector_exact.h), and Monte Carlo (independent, with its own noise). Where the first says the
// error is above half the target accuracy (large pixels), every pixel is split 2 x 2, 4 x 4, ...
// until it is not.
MeasuredSlides measureExact(const SlideProjector& projector, const SimulationSpec& spec, const BasisPair& pair,
                            const FilterModel& filter, const Simulator& sim,
                            std::chrono::steady_clock::time_point start) {
  const LightFieldGeometry& g = spec.geometry;
  const SeparableFilter sf = separableFilter(spec, pair, filter.slides);
  const std::shared_ptr<const ProjectorSlideTables> tables = projectorSlideTables(projector);
  MeasuredSlides out;
  out.geometry = g;
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  constexpr int kCheckPixels = 48, kCheckSamples = 2048, kMaxSplit = 16;
  std::vector<std::array<int, 4>> picks;  // (m, n, k, j) with light
  std::vector<double> value, finer;
  double refine = 0;
  ExactStats stats;
  // One pixel alone, integrated with its pixel split `split` x `split`: (positive + negative,
  // positive - negative), channel means.
  auto onePixel = [&](const std::array<int, 4>& pick, int split) {
    const auto [m, n, k, j] = pick;
    LightFieldGeometry one = g;
    one.Nu = one.Nv = 1;
    one.centre = {g.uView(m), g.vView(n)};
    one.W = one.H = 1;
    one.sw = one.sh = 0;
    one.mCentre = {g.s0() + (g.offsetS(m) + k + 0.5) * g.ds, g.t0() + (g.offsetT(n) + j + 0.5) * g.dt};
    std::vector<float> sp, sn;
    measureSlideProjectorExact(projector, one, sf, sp, sn, nullptr, false, split, tables.get());
    return std::pair{(static_cast<double>(sp[0]) + sp[1] + sp[2]) / 3,
                     (static_cast<double>(sp[0]) - sn[0] + sp[1] - sn[1] + sp[2] - sn[2]) / 3};
  };
  // The check pixels: random ones with light through the positive part.
  {
    Rng rng(spec.seed, 0xe4ac7);
    std::vector<std::array<int, 4>> candidates(100 * kCheckPixels);
    for (auto& c : candidates)
      c = {std::min(g.Nu - 1, static_cast<int>(rng.uniform() * g.Nu)), std::min(g.Nv - 1, static_cast<int>(rng.uniform() * g.Nv)),
           std::min(g.W - 1, static_cast<int>(rng.uniform() * g.W)), std::min(g.H - 1, static_cast<int>(rng.uniform() * g.H))};
    for (size_t first = 0; first < candidates.size() && static_cast<int>(picks.size()) < kCheckPixels;
         first += 2 * kCheckPixels) {
      const size_t count = std::min(candidates.size() - first, size_t{2} * kCheckPixels);
      std::vector<std::pair<double, double>> v(count);
      parallelFor(0, static_cast<int64_t>(count), [&](int64_t i) { v[static_cast<size_t>(i)] = onePixel(candidates[first + static_cast<size_t>(i)], 1); });
      for (size_t i = 0; i < count && static_cast<int>(picks.size()) < kCheckPixels; ++i)
        if (v[i].first > 0) {
          picks.push_back(candidates[first + i]);
          value.push_back(v[i].second);
        }
    }
  }
  // The pixel split: the smallest whose result the same integral split 4 x 4 finer confirms to
  // half the target accuracy (decided on the check pixels, then the whole measurement once).
  int split = 1;
  for (;; split *= 2) {
    if (split > 1)
      parallelFor(0, static_cast<int64_t>(picks.size()), [&](int64_t p) {
        value[static_cast<size_t>(p)] = onePixel(picks[static_cast<size_t>(p)], split).second;
      });
    finer.assign(picks.size(), 0.0);
    parallelFor(0, static_cast<int64_t>(picks.size()), [&](int64_t p) {
      finer[static_cast<size_t>(p)] = onePixel(picks[static_cast<size_t>(p)], 4 * split).second;
    });
    double sq = 0, diff = 0;
    for (size_t p = 0; p < picks.size(); ++p) {
      sq += finer[p] * finer[p];
      diff += (value[p] - finer[p]) * (value[p] - finer[p]);
    }
    refine = sq > 0 ? std::sqrt(diff / sq) : 0;
    if (refine <= 0.5 * spec.accuracy || 2 * split > kMaxSplit ||
        g.viewCount() * W * H * static_cast<size_t>(4 * split * split) > (size_t{1} << 28))
      break;
    if (!quiet())
      fmt::print(stderr, "simulate: the exact integral's per-pixel error is {:.2g} % with pixels split {} x {}; "
                         "splitting {} x {}\n", 100 * refine, split, split, 2 * split, 2 * split);
  }
  out.pixelSplit = split;
  measureSlideProjectorExact(projector, g, sf, out.positive, out.negative, &stats, true, split, tables.get());
  // Monte Carlo on the same pixels.
  std::vector<double> mc(picks.size()), mcVar(picks.size());
  parallelFor(0, static_cast<int64_t>(picks.size()), [&](int64_t p) {
    const auto [m, n, k, j] = picks[static_cast<size_t>(p)];
    const PixelEstimate e = sim.pixel(m, n, k, j, kCheckSamples, false);
    mc[static_cast<size_t>(p)] = (e.pos[0] + e.pos[1] + e.pos[2] - e.neg[0] - e.neg[1] - e.neg[2]) / 3;
    mcVar[static_cast<size_t>(p)] = e.variance;
  });
  double sq = 0, dMc = 0, var = 0;
  for (size_t p = 0; p < picks.size(); ++p) {
    sq += finer[p] * finer[p];
    dMc += (value[p] - mc[p]) * (value[p] - mc[p]);
    var += mcVar[p];
  }
  out.exact = true;
  out.relativeError = std::sqrt(refine * refine + stats.geometryError * stats.geometryError +
                                stats.filterResidual * stats.filterResidual);
  out.checkDifference = sq > 0 ? std::sqrt(dMc / sq) : 0;
  out.checkNoise = sq > 0 ? std::sqrt(var / sq) : 0;
  out.checkPixels = static_cast<int>(picks.size());
  out.hasNegative = spec.prefilter == Prefilter::Dual;
  if (filter.slides) {
    out.scalePositive = filter.slides->scalePositive;
    out.scaleNegative = filter.slides->scaleNegative;
  }
  const float invP = static_cast<float>(1 / out.scalePositive), invN = static_cast<float>(1 / out.scaleNegative);
  for (float& x : out.positive) x *= invP;
  for (float& x : out.negative) x *= invN;
  if (!out.hasNegative) std::fill(out.negative.begin(), out.negative.end(), 0.0f);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// Forward photon splatting (Integrator::Forward). A ray of power P emitted by the model crosses S
// at u and M at s; the flux through du on S and ds on M is L cos^2 / R^2 du ds, so
//   E_mn[pixel] = 1 / (N A_pixel) sum_i P_i T_mn(u_i) [s_i in the pixel]
// is an unbiased estimate of Eq. 5 averaged over the pixel, for every view at once: each photon
// is added to every view whose filter it passes. Sums are fixed-point integers (one quantum is
// 2^-30 of the largest single contribution seen in the pilot), so the result is the same for a
// seed whatever the threads and their order. The error estimate is the photon-noise variance
// sum_pixels (sum_i x_i^2 - (sum_i x_i)^2 / N) / N^2 against sum_pixels mean^2.
// Where the photons come from: the model's own emission (random, as many as the accuracy needs)
// or a fixed ray set (a measured ray file: every ray once, each with its own flux; the same
// estimator with P_i = N flux_i).
struct PhotonSource {
  const Luminaire* lum = nullptr;
  const RayList* rays = nullptr;
  double rayScale = 0;  // rays: N, the photon count the sums are divided by

  bool next(Rng& rng, int64_t index, EmittedRay& r) const {
    if (lum) {
      const auto ray = lum->sample(rng);
      if (!ray) return false;
      r = *ray;
      return true;
    }
    if (index < 0 || static_cast<size_t>(index) >= rays->size()) return false;
    const size_t i = static_cast<size_t>(index);
    r.origin = rays->origins[i];
    r.direction = rays->directions[i];
    for (size_t c = 0; c < 3; ++c) r.power[c] = rays->flux[i][c] * rayScale;
    return true;
  }
};

// Where one photon lands in the forward estimate: every view whose filter it passes on S, with the
// filter's weights there, and the pixel it reaches on M.
struct Splat {
  size_t index;     // into the view arrays (channel 0)
  double pos, neg;  // transmittances (with the slides' scale factors)
};
class ForwardSplatter {
 public:
  ForwardSplatter(const LightFieldGeometry& g, const FilterModel& filter) : g_(g), filter_(filter) {}
  void splats(const Vec3& o, const Vec3& w, std::vector<Splat>& out) const {
    const LightFieldGeometry& g = g_;
    out.clear();
    if (!(w.z > 0)) return;
    const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
    const double tS = (g.zS - o.z) / w.z;
    const double u = o.x + w.x * tS, v = o.y + w.y * tS;
    const double s = u + w.x * g.d / w.z, t = v + w.y * g.d / w.z;
    const double u0 = g.uView(0), v0 = g.vView(0);
    const int m0 = std::max(0, static_cast<int>(std::ceil((u - filter_.halfU - u0) / g.du))),
              m1 = std::min(g.Nu - 1, static_cast<int>(std::floor((u + filter_.halfU - u0) / g.du)));
    const int n0 = std::max(0, static_cast<int>(std::ceil((v - filter_.halfV - v0) / g.dv))),
              n1 = std::min(g.Nv - 1, static_cast<int>(std::floor((v + filter_.halfV - v0) / g.dv)));
    const double ks = std::floor((s - g.s0()) / g.ds), jt = std::floor((t - g.t0()) / g.dt);
    if (!std::isfinite(ks) || !std::isfinite(jt)) return;
    for (int nn = n0; nn <= n1; ++nn) {
      const double j = jt - g.offsetT(nn);
      if (j < 0 || j >= g.H) continue;
      for (int mm = m0; mm <= m1; ++mm) {
        const double k = ks - g.offsetS(mm);
        if (k < 0 || k >= g.W) continue;
        double wp = 0, wn = 0;
        filter_.eval(u - g.uView(mm), v - g.vView(nn), wp, wn);
        if (wp == 0 && wn == 0) continue;
        const size_t view = static_cast<size_t>(nn) * g.Nu + static_cast<size_t>(mm);
        out.push_back({((view * H + static_cast<size_t>(j)) * W + static_cast<size_t>(k)) * 3, wp, wn});
      }
    }
  }

 private:
  const LightFieldGeometry& g_;
  const FilterModel& filter_;
};

// The largest irradiance one photon adds to one pixel, over a pilot run (for the fixed-point
// quantum of the sums).
double largestContribution(const PhotonSource& src, const ForwardSplatter& splatter, int64_t photons, uint64_t seed,
                           double pixelArea) {
  double maxContribution = 0;
  Rng rng(seed, 0xf0a1d);
  std::vector<Splat> sp;
  EmittedRay r;
  for (int64_t i = 0; i < photons; ++i) {
    if (!src.next(rng, i, r)) continue;
    splatter.splats(r.origin, r.direction, sp);
    const double p = std::max({r.power[0], r.power[1], r.power[2]});
    for (const Splat& x : sp) maxContribution = std::max(maxContribution, p * std::max(x.pos, x.neg) / pixelArea);
  }
  return maxContribution;
}

MeasuredSlides measureForward(const PhotonSource& source, const SimulationSpec& spec, const FilterModel& filter,
                              std::chrono::steady_clock::time_point start) {
  const LightFieldGeometry& g = spec.geometry;
  if (spec.prefilter == Prefilter::Pinhole)
    failParameter("integrator", "forward: a pinhole has no area for photons to pass through; use mc or auto");
  if (spec.maxPhotons < (int64_t{1} << 16)) failParameter("max photons", "at least 65536");
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  const size_t n = g.viewCount() * W * H * 3;
  const double pixelArea = g.ds * g.dt;
  constexpr int64_t kChunk = 1 << 15;
  const ForwardSplatter splatter(g, filter);
  // Pilot: the largest contribution (for the fixed-point quantum) and the error per photon count.
  const bool fixed = source.rays != nullptr;
  const int64_t fixedChunks = fixed ? std::max<int64_t>(1, (static_cast<int64_t>(source.rays->size()) + kChunk - 1) / kChunk) : 0;
  PhotonSource src = source;
  if (fixed) src.rayScale = static_cast<double>(fixedChunks * kChunk);
  const int64_t pilotPhotons =
      fixed ? static_cast<int64_t>(source.rays->size()) : std::min<int64_t>(spec.maxPhotons, int64_t{1} << 18);
  const double maxContribution = largestContribution(src, splatter, pilotPhotons, spec.seed, pixelArea);
  MeasuredSlides out;
  out.geometry = g;
  out.hasNegative = spec.prefilter == Prefilter::Dual;
  if (filter.slides) {
    out.scalePositive = filter.slides->scalePositive;
    out.scaleNegative = filter.slides->scaleNegative;
  }
  out.positive.assign(n, 0.0f);
  out.negative.assign(n, 0.0f);
  if (!(maxContribution > 0)) {  // no light reaches any view
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  const double quantum = maxContribution * std::ldexp(1.0, -30);
  std::vector<std::atomic<int64_t>> pos(n), neg(n);
  for (size_t i = 0; i < n; ++i) {
    pos[i].store(0, std::memory_order_relaxed);
    neg[i].store(0, std::memory_order_relaxed);
  }
  std::vector<double> chunkSq;  // per chunk: sum of x^2 over its splats (channel mean, pos - neg)
  // Emits chunks [c0, c1) into the sums.
  auto emit = [&](int64_t c0, int64_t c1, Progress* progress) {
    chunkSq.resize(static_cast<size_t>(c1), 0.0);
    parallelFor(c0, c1, [&](int64_t c) {
      Rng rng(spec.seed, static_cast<uint64_t>(c));
      std::vector<Splat> sp;
      double sq = 0;
      EmittedRay r;
      const EmittedRay* ray = &r;
      for (int64_t i = 0; i < kChunk; ++i) {
        if (!src.next(rng, c * kChunk + i, r)) continue;
        splatter.splats(ray->origin, ray->direction, sp);
        for (const Splat& x : sp) {
          double mean = 0;
          for (int ch = 0; ch < 3; ++ch) {
            const double e = ray->power[static_cast<size_t>(ch)] / pixelArea;
            mean += e * (x.pos - x.neg) / 3;
            const auto qp = static_cast<int64_t>(std::llround(e * x.pos / quantum));
            const auto qn = static_cast<int64_t>(std::llround(e * x.neg / quantum));
            if (qp) pos[x.index + static_cast<size_t>(ch)].fetch_add(qp, std::memory_order_relaxed);
            if (qn) neg[x.index + static_cast<size_t>(ch)].fetch_add(qn, std::memory_order_relaxed);
          }
          sq += mean * mean;
        }
      }
      chunkSq[static_cast<size_t>(c)] = sq;
      if (progress) progress->advance();
    });
  };
  // The relative RMSE after `chunks` chunks.
  auto error = [&](int64_t chunks) {
    const double N = static_cast<double>(chunks * kChunk);
    double sq = 0, sumMean2 = 0;
    for (int64_t c = 0; c < chunks; ++c) sq += chunkSq[static_cast<size_t>(c)];
    for (size_t i = 0; i < n; i += 3) {
      double m = 0;
      for (int ch = 0; ch < 3; ++ch)
        m += static_cast<double>(pos[i + static_cast<size_t>(ch)].load(std::memory_order_relaxed) -
                                 neg[i + static_cast<size_t>(ch)].load(std::memory_order_relaxed)) / 3;
      m *= quantum;  // sum_i x_i
      sumMean2 += m * m;
    }
    const double var = std::max(0.0, sq - sumMean2 / N) / (N * N);
    return sumMean2 > 0 ? std::sqrt(var / (sumMean2 / (N * N))) : 0.0;
  };
  const int64_t maxChunks = fixed ? fixedChunks : std::max<int64_t>(1, spec.maxPhotons / kChunk);
  int64_t chunks = fixed ? fixedChunks : std::min<int64_t>(maxChunks, 32);
  if (fixed) {
    Progress progress("import (rays through the filters)", chunks);
    emit(0, chunks, &progress);
    progress.done();
  } else {
    emit(0, chunks, nullptr);
  }
  double err = error(chunks);
  if (!fixed && err > spec.accuracy && chunks < maxChunks) {
    const double need = static_cast<double>(chunks) * (err / spec.accuracy) * (err / spec.accuracy) * 1.1;
    const int64_t target = std::min<int64_t>(maxChunks, static_cast<int64_t>(std::ceil(need)));
    Progress progress(fmt::format("simulate setup {} ({}, forward photons)", toString(spec.setup), toString(spec.prefilter)),
                      target - chunks);
    emit(chunks, target, &progress);
    progress.done();
    chunks = target;
    err = error(chunks);
  }
  const double scale = quantum / static_cast<double>(chunks * kChunk);
  for (size_t i = 0; i < n; ++i) {
    out.positive[i] = static_cast<float>(static_cast<double>(pos[i].load(std::memory_order_relaxed)) * scale / out.scalePositive);
    out.negative[i] = out.hasNegative
                          ? static_cast<float>(static_cast<double>(neg[i].load(std::memory_order_relaxed)) * scale / out.scaleNegative)
                          : 0.0f;
  }
  out.relativeError = err;
  out.photons = fixed ? static_cast<int64_t>(source.rays->size()) : chunks * kChunk;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// The steps of measureSlides.

void checkSimulationSpec(const SimulationSpec& spec) {
  spec.geometry.validate();
  if (!(spec.accuracy > 0) || spec.accuracy > 1) failParameter("accuracy", "must be in (0, 1], got {}", spec.accuracy);
  if (spec.maxSamplesPerPixel < 16) failParameter("max samples per pixel", "at least 16");
  if (spec.noise.enabled && (spec.noise.bits < 1 || spec.noise.bits > 24)) failParameter("bits", "must be in [1, 24]");
  if (spec.noise.median5x5 && spec.setup != Setup::B) failParameter("median filter", "the 5x5 median filter belongs to Setup B");
}

// The prefilter as the estimators see it: its support, the printed slides (made into `slides`)
// or the ideal dual, and its exact positive and negative integrals (for the control variate).
FilterModel filterModel(const SimulationSpec& spec, const BasisPair& pair, std::optional<FilterSlides>& slides) {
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
      failParameter("ideal filter", "printed slides are square: use equal filter spacing or ideal filters");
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
  plan.controlVariate = spec.prefilter != Prefilter::Pinhole && errorCv < errorPlain / std::sqrt(2.0);
  const double pilotError = plan.controlVariate ? errorCv : errorPlain;
  plan.samples = pilotSamples;
  if (pilotError > spec.accuracy) {
    const double factor = (pilotError / spec.accuracy) * (pilotError / spec.accuracy);
    while (plan.samples < pilotSamples * factor && plan.samples * kReplicates * 2 <= spec.maxSamplesPerPixel)
      plan.samples *= 2;
  }
  return plan;
}

// Every view, every pixel by backward Monte Carlo: the positive and negative parts measured
// separately.
MeasuredSlides measureMonteCarlo(const Simulator& sim, const SimulationSpec& spec, const FilterModel& filter,
                                 std::chrono::steady_clock::time_point start) {
  const LightFieldGeometry& g = spec.geometry;
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  const MonteCarloPlan plan = planMonteCarlo(sim, spec);
  std::vector<float> pos(g.viewCount() * W * H * 3), neg(pos.size());
  double totalVar = 0, totalSq = 0;
  std::mutex mutex;
  Progress progress(fmt::format("simulate setup {} ({})", toString(spec.setup), toString(spec.prefilter)),
                    static_cast<int64_t>(g.viewCount()));
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
    const int m = static_cast<int>(v % g.Nu), n = static_cast<int>(v / g.Nu);
    double var = 0, sq = 0;
    for (int j = 0; j < g.H; ++j)
      for (int k = 0; k < g.W; ++k) {
        const PixelEstimate e = sim.pixel(m, n, k, j, plan.samples, plan.controlVariate);
        const size_t i = ((static_cast<size_t>(v) * H + static_cast<size_t>(j)) * W + static_cast<size_t>(k)) * 3;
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

  MeasuredSlides out;
  out.geometry = g;
  out.hasNegative = spec.prefilter == Prefilter::Dual;
  if (filter.slides) {
    out.scalePositive = filter.slides->scalePositive;
    out.scaleNegative = filter.slides->scaleNegative;
  }
  const float invP = static_cast<float>(1 / out.scalePositive), invN = static_cast<float>(1 / out.scaleNegative);
  for (float& x : pos) x *= invP;
  for (float& x : neg) x *= invN;
  out.positive = std::move(pos);
  if (out.hasNegative) out.negative = std::move(neg);
  else out.negative.assign(out.positive.size(), 0.0f);
  out.relativeError = totalSq > 0 ? std::sqrt(totalVar / totalSq) : 0;
  out.samplesPerPixel = plan.samples * kReplicates;
  out.controlVariate = plan.controlVariate;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// The measurement of a luminaire model (lum) or of a fixed ray set (rays, forward splatting
// only), by the integrator the spec picks.
MeasuredSlides measureSlidesFrom(const Luminaire* lumPtr, const RayList* rays, const SimulationSpec& spec) {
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
    failParameter("integrator", "exact: only the slide projector has an exact integral (its thin lens makes Eq. 5 "
         "separable); use auto or mc for '{}'", lum.name());
  if (spec.integrator == Integrator::Forward) return measureForward(PhotonSource{&lum, nullptr}, spec, filter, start);
  if (projector && spec.integrator != Integrator::MonteCarlo)
    return measureExact(*projector, spec, pair, filter, sim, start);
  return measureMonteCarlo(sim, spec, filter, start);
}

}  // namespace

MeasuredSlides measureSlides(const Luminaire& lum, const SimulationSpec& spec) {
  return measureSlidesFrom(&lum, nullptr, spec);
}

MeasuredSlides measureRays(const RayList& rays, const SimulationSpec& spec) {
  LUXFIELD_CHECK(rays.origins.size() == rays.directions.size() && rays.origins.size() == rays.flux.size());
  if (spec.prefilter == Prefilter::Pinhole) fail("import: a pinhole has no area for rays to pass through");
  return measureSlidesFrom(nullptr, &rays, spec);
}

LightField simulate(const Luminaire& lum, const SimulationSpec& spec, SimulationReport* report) {
  const auto start = std::chrono::steady_clock::now();
  MeasuredSlides parts = measureSlides(lum, spec);
  const LightFieldGeometry& g = spec.geometry;
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  const BasisPair pair = makeBasisPair(spec.basis);
  std::vector<float>& pos = parts.positive;
  std::vector<float>& neg = parts.negative;
  {
    const float sp = static_cast<float>(parts.scalePositive), sn = static_cast<float>(parts.scaleNegative);
    for (float& x : pos) x *= sp;
    for (float& x : neg) x *= sn;
  }
  const int samples = parts.samplesPerPixel / kReplicates;
  const bool controlVariate = parts.controlVariate;

  // 3. Setup B: the screen's radiance as the camera records it (albedo / pi, natural cos^4
  //    vignetting), noise on that signal, then the calibration back to irradiance on M.
  auto cameraFactor = [&](size_t v, size_t j, size_t k) {
    if (spec.setup != Setup::B) return 1.0;
    const double x = (static_cast<double>(k) + 0.5 - 0.5 * g.W) * g.ds, y = (static_cast<double>(j) + 0.5 - 0.5 * g.H) * g.dt;
    (void)v;
    const double c = spec.cameraDistance / std::sqrt(x * x + y * y + spec.cameraDistance * spec.cameraDistance);
    return spec.screenAlbedo / kPi * c * c * c * c;
  };
  for (std::vector<float>* part : {&pos, &neg})
    for (size_t v = 0; v < g.viewCount(); ++v)
      for (size_t j = 0; j < H; ++j)
        for (size_t k = 0; k < W; ++k)
          for (size_t c = 0; c < 3; ++c) {
            float& x = (*part)[((v * H + j) * W + k) * 3 + c];
            x = static_cast<float>(x * cameraFactor(v, j, k));
          }

  // 4. Sensor noise: shot noise, dark current (subtracted by a dark frame), read noise, ADC.
  if (spec.noise.enabled) {
    const NoiseSpec& ns = spec.noise;
    for (std::vector<float>* part : {&pos, &neg}) {
      float peak = 0;
      for (float x : *part) peak = std::max(peak, x);
      if (!(peak > 0)) continue;
      const double gain = 0.8 * ns.fullWell / peak;  // electrons per unit
      const double levels = std::ldexp(1.0, ns.bits) - 1;
      const uint64_t partSeed = spec.seed ^ (part == &pos ? 0x9051ULL : 0x4e6ULL);
      parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
        Rng rng(partSeed, static_cast<uint64_t>(v));
        float* view = &(*part)[static_cast<size_t>(v) * W * H * 3];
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
  }

  // 5. Calibration (Setup B) and the software correction: E = sP E+ - sN E- (the scale factors
  //    are already in pos and neg).
  std::vector<float> views(pos.size());
  for (size_t v = 0; v < g.viewCount(); ++v)
    for (size_t j = 0; j < H; ++j)
      for (size_t k = 0; k < W; ++k)
        for (size_t c = 0; c < 3; ++c) {
          const size_t i = ((v * H + j) * W + k) * 3 + c;
          views[i] = static_cast<float>((static_cast<double>(pos[i]) - neg[i]) / cameraFactor(v, j, k));
        }

  const double error = parts.relativeError;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report)
    *report = {error, parts.exact ? 0 : samples * kReplicates, seconds, parts.exact, parts.checkDifference,
               parts.checkNoise, parts.checkPixels, parts.pixelSplit, parts.photons};
  LightFieldInfo info;
  info.basis = spec.basis;
  info.dualSpec = pair.dual.spec;
  info.prefilter = spec.prefilter;
  info.unit = "W/m^2";
  info.description = fmt::format("{} measured in setup {} with the {} prefilter (simulated)", lum.name(),
                                 toString(spec.setup), toString(spec.prefilter));
  info.provenance = {
      {"luminaire", lum.name()},
      {"luminaireParameters", lum.parameters()},
      {"simulator",
       {{"setup", toString(spec.setup)},
        {"prefilter", toString(spec.prefilter)},
        {"printedSlides", spec.prefilter == Prefilter::Dual && !spec.idealFilter},
        {"printDpi", spec.printDpi},
        {"integrator", parts.exact ? "exact" : parts.photons > 0 ? "forward" : "mc"},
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
  return LightField(g, info, views);
}

}  // namespace luxfield
