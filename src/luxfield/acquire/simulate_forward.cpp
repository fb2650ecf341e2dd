// Forward photon splatting: every photon of the model (or of a ray file) added to every view whose
// filter it passes.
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

namespace luxfield::detail {
namespace {

// Forward photon splatting (Integrator::Forward). A ray of power P emitted by the model crosses S
// at u and M at s; the flux through du on S and ds on M is L cos^2 / R^2 du ds, so
//   E_mn[pixel] = 1 / (N A_pixel) sum_i P_i T_mn(u_i) [s_i in the pixel]
// is an unbiased estimate of Eq. 5 averaged over the pixel, for every view at once: each photon
// is added to every view whose filter it passes. Sums are fixed-point integers (one quantum is
// 2^-30 of the largest single contribution seen in the pilot), so the result is the same for a
// seed whatever the threads and their order. The error estimate is the photon-noise variance
// sum_pixels (sum_i x_i^2 - (sum_i x_i)^2 / N) / N^2 against sum_pixels mean^2.
// Where one photon lands in the forward estimate: every view whose filter it passes on S, with the
// filter's weights there, and the pixel it reaches on M.
struct Splat {
  size_t index;     // into the view arrays (channel 0)
  double pos, neg;  // transmittances (with the slides' scale factors)
};
class ForwardSplatter {
 public:
  ForwardSplatter(const LightFieldGeometry& g, const FilterModel& filter)
      : g_(g), filter_(filter) {}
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
              m1 =
                  std::min(g.Nu - 1, static_cast<int>(std::floor((u + filter_.halfU - u0) / g.du)));
    const int n0 = std::max(0, static_cast<int>(std::ceil((v - filter_.halfV - v0) / g.dv))),
              n1 =
                  std::min(g.Nv - 1, static_cast<int>(std::floor((v + filter_.halfV - v0) / g.dv)));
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
        out.push_back(
            {((view * H + static_cast<size_t>(j)) * W + static_cast<size_t>(k)) * 3, wp, wn});
      }
    }
  }

 private:
  const LightFieldGeometry& g_;
  const FilterModel& filter_;
};

// The largest irradiance one photon adds to one pixel, over a pilot run (for the fixed-point
// quantum of the sums).
double largestContribution(const PhotonSource& src, const ForwardSplatter& splatter,
                           int64_t photons, uint64_t seed, double pixelArea) {
  double maxContribution = 0;
  Rng rng(seed, 0xf0a1d);
  std::vector<Splat> sp;
  EmittedRay r;
  for (int64_t i = 0; i < photons; ++i) {
    if (!src.next(rng, i, r)) continue;
    splatter.splats(r.origin, r.direction, sp);
    const double p = std::max({r.power[0], r.power[1], r.power[2]});
    for (const Splat& x : sp)
      maxContribution = std::max(maxContribution, p * std::max(x.pos, x.neg) / pixelArea);
  }
  return maxContribution;
}

}  // namespace

namespace {

constexpr int64_t kChunk = 1 << 15;  // photons a chunk (each chunk its own random stream)

// The views' sums of the splats, in fixed point (quantum per unit: the same sums whatever order
// the threads add in), and per chunk the sum of its splats' squares for the error estimate.
class ForwardSums {
 public:
  ForwardSums(size_t n, double quantum) : n_(n), quantum_(quantum), pos_(n), neg_(n) {
    for (size_t i = 0; i < n; ++i) {
      pos_[i].store(0, std::memory_order_relaxed);
      neg_[i].store(0, std::memory_order_relaxed);
    }
  }

  // Emits chunks [c0, c1) into the sums.
  void emit(int64_t c0, int64_t c1, const PhotonSource& src, const ForwardSplatter& splatter,
            uint64_t seed, double pixelArea, Progress* progress) {
    chunkSq_.resize(static_cast<size_t>(c1), 0.0);
    parallelFor(c0, c1, [&](int64_t c) {
      Rng rng(seed, static_cast<uint64_t>(c));
      std::vector<Splat> sp;
      double sq = 0;
      EmittedRay r;
      for (int64_t i = 0; i < kChunk; ++i) {
        if (!src.next(rng, c * kChunk + i, r)) continue;
        splatter.splats(r.origin, r.direction, sp);
        for (const Splat& x : sp) {
          double mean = 0;
          for (int ch = 0; ch < 3; ++ch) {
            const double e = r.power[static_cast<size_t>(ch)] / pixelArea;
            mean += e * (x.pos - x.neg) / 3;
            const auto qp = static_cast<int64_t>(std::llround(e * x.pos / quantum_));
            const auto qn = static_cast<int64_t>(std::llround(e * x.neg / quantum_));
            if (qp)
              pos_[x.index + static_cast<size_t>(ch)].fetch_add(qp, std::memory_order_relaxed);
            if (qn)
              neg_[x.index + static_cast<size_t>(ch)].fetch_add(qn, std::memory_order_relaxed);
          }
          sq += mean * mean;
        }
      }
      chunkSq_[static_cast<size_t>(c)] = sq;
      if (progress) progress->advance();
    });
  }

  // The relative RMSE after `chunks` chunks.
  double relativeError(int64_t chunks) const {
    const double N = static_cast<double>(chunks * kChunk);
    double sq = 0, sumMean2 = 0;
    for (int64_t c = 0; c < chunks; ++c) sq += chunkSq_[static_cast<size_t>(c)];
    for (size_t i = 0; i < n_; i += 3) {
      double m = 0;
      for (size_t ch = 0; ch < 3; ++ch)
        m += static_cast<double>(pos_[i + ch].load(std::memory_order_relaxed) -
                                 neg_[i + ch].load(std::memory_order_relaxed)) /
             3;
      m *= quantum_;  // sum_i x_i
      sumMean2 += m * m;
    }
    const double var = std::max(0.0, sq - sumMean2 / N) / (N * N);
    return sumMean2 > 0 ? std::sqrt(var / (sumMean2 / (N * N))) : 0.0;
  }

  // The mean per photon over `chunks` chunks, into the slides' views (per unit scale factor).
  void into(MeasuredSlides& out, int64_t chunks) const {
    const double scale = quantum_ / static_cast<double>(chunks * kChunk);
    for (size_t i = 0; i < n_; ++i) {
      out.positive[i] = static_cast<float>(
          static_cast<double>(pos_[i].load(std::memory_order_relaxed)) * scale / out.scalePositive);
      out.negative[i] =
          out.hasNegative
              ? static_cast<float>(static_cast<double>(neg_[i].load(std::memory_order_relaxed)) *
                                   scale / out.scaleNegative)
              : 0.0f;
    }
  }

 private:
  size_t n_;
  double quantum_;
  std::vector<std::atomic<int64_t>> pos_, neg_;
  std::vector<double> chunkSq_;
};

}  // namespace

MeasuredSlides measureForward(const PhotonSource& source, const SimulationSpec& spec,
                              const FilterModel& filter,
                              std::chrono::steady_clock::time_point start) {
  const LightFieldGeometry& g = spec.geometry;
  if (spec.prefilter == Prefilter::Pinhole)
    failParameter("integrator",
                  "forward: a pinhole has no area for photons to pass through; use mc or auto");
  if (spec.maxPhotons < (int64_t{1} << 16)) failParameter("max photons", "at least 65536");
  const size_t n = g.viewCount() * static_cast<size_t>(g.W) * static_cast<size_t>(g.H) * 3;
  const double pixelArea = g.ds * g.dt;
  const ForwardSplatter splatter(g, filter);
  // Pilot: the largest contribution (for the fixed-point quantum) and the error per photon count.
  const bool fixed = source.rays != nullptr;
  const int64_t fixedChunks =
      fixed
          ? std::max<int64_t>(1, (static_cast<int64_t>(source.rays->size()) + kChunk - 1) / kChunk)
          : 0;
  PhotonSource src = source;
  if (fixed) src.rayScale = static_cast<double>(fixedChunks * kChunk);
  const int64_t pilotPhotons = fixed ? static_cast<int64_t>(source.rays->size())
                                     : std::min<int64_t>(spec.maxPhotons, int64_t{1} << 18);
  const double maxContribution =
      largestContribution(src, splatter, pilotPhotons, spec.seed, pixelArea);
  MeasuredSlides out = emptyMeasurement(spec, filter);
  out.positive.assign(n, 0.0f);
  out.negative.assign(n, 0.0f);
  if (!(maxContribution > 0)) {  // no light reaches any view
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  ForwardSums sums(n, maxContribution * std::ldexp(1.0, -30));
  const int64_t maxChunks = fixed ? fixedChunks : std::max<int64_t>(1, spec.maxPhotons / kChunk);
  int64_t chunks = fixed ? fixedChunks : std::min<int64_t>(maxChunks, 32);
  if (fixed) {
    Progress progress("import (rays through the filters)", chunks);
    sums.emit(0, chunks, src, splatter, spec.seed, pixelArea, &progress);
    progress.done();
  } else {
    sums.emit(0, chunks, src, splatter, spec.seed, pixelArea, nullptr);
  }
  double err = sums.relativeError(chunks);
  if (!fixed && err > spec.accuracy && chunks < maxChunks) {
    const double need =
        static_cast<double>(chunks) * (err / spec.accuracy) * (err / spec.accuracy) * 1.1;
    const int64_t target = std::min<int64_t>(maxChunks, static_cast<int64_t>(std::ceil(need)));
    Progress progress(fmt::format("simulate setup {} ({}, forward photons)", toString(spec.setup),
                                  toString(spec.prefilter)),
                      target - chunks);
    sums.emit(chunks, target, src, splatter, spec.seed, pixelArea, &progress);
    progress.done();
    chunks = target;
    err = sums.relativeError(chunks);
  }
  sums.into(out, chunks);
  out.relativeError = err;
  out.photons = fixed ? static_cast<int64_t>(source.rays->size()) : chunks * kChunk;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace luxfield::detail
