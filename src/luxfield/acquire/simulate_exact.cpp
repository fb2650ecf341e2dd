// The slide projector measured by the exact integral (projector_exact.h), with two checks on a
// sample of pixels.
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

// The exact integral for the slide projector, with two checks on a sample of pixels: the same
// integral with every pixel split 4 x 4 finer (what the per-pixel approximations cost, see
// projector_exact.h), and Monte Carlo (independent, with its own noise). Where the first says the
// error is above half the target accuracy (large pixels), every pixel is split 2 x 2, 4 x 4, ...
// until it is not.
namespace {

constexpr int kCheckPixels = 48, kCheckSamples = 2048, kMaxSplit = 16;

// The exact integral on single pixels, to choose the pixel split and to check the whole
// measurement: the check pixels (random ones with light), their values at the split chosen and
// 4 x 4 finer.
struct ExactCheck {
  const SlideProjector& projector;
  const LightFieldGeometry& g;
  const SeparableFilter& sf;
  const ProjectorSlideTables* tables;
  std::vector<std::array<int, 4>> picks;  // (m, n, k, j) with light
  std::vector<double> value, finer;
  double refine = 0;  // the relative RMS difference between the two

  // One pixel alone, integrated with its pixel split `split` x `split`: (positive + negative,
  // positive - negative), channel means.
  std::pair<double, double> onePixel(const std::array<int, 4>& pick, int split) const {
    const auto [m, n, k, j] = pick;
    LightFieldGeometry one = g;
    one.Nu = one.Nv = 1;
    one.centre = {g.uView(m), g.vView(n)};
    one.W = one.H = 1;
    one.sw = one.sh = 0;
    one.mCentre = {g.s0() + (g.offsetS(m) + k + 0.5) * g.ds,
                   g.t0() + (g.offsetT(n) + j + 0.5) * g.dt};
    std::vector<float> sp, sn;
    measureSlideProjectorExact(projector, one, sf, sp, sn, nullptr, false, split, tables);
    return std::pair{(static_cast<double>(sp[0]) + sp[1] + sp[2]) / 3,
                     (static_cast<double>(sp[0]) - sn[0] + sp[1] - sn[1] + sp[2] - sn[2]) / 3};
  }

  // The check pixels: random ones with light through the positive part.
  void pick(uint64_t seed) {
    Rng rng(seed, 0xe4ac7);
    std::vector<std::array<int, 4>> candidates(100 * kCheckPixels);
    for (auto& c : candidates)
      c = {std::min(g.Nu - 1, static_cast<int>(rng.uniform() * g.Nu)),
           std::min(g.Nv - 1, static_cast<int>(rng.uniform() * g.Nv)),
           std::min(g.W - 1, static_cast<int>(rng.uniform() * g.W)),
           std::min(g.H - 1, static_cast<int>(rng.uniform() * g.H))};
    for (size_t first = 0;
         first < candidates.size() && static_cast<int>(picks.size()) < kCheckPixels;
         first += 2 * kCheckPixels) {
      const size_t count = std::min(candidates.size() - first, size_t{2} * kCheckPixels);
      std::vector<std::pair<double, double>> v(count);
      parallelFor(0, static_cast<int64_t>(count), [&](int64_t i) {
        v[static_cast<size_t>(i)] = onePixel(candidates[first + static_cast<size_t>(i)], 1);
      });
      for (size_t i = 0; i < count && static_cast<int>(picks.size()) < kCheckPixels; ++i)
        if (v[i].first > 0) {
          picks.push_back(candidates[first + i]);
          value.push_back(v[i].second);
        }
    }
  }

  // The pixel split: the smallest whose result the same integral split 4 x 4 finer confirms to
  // half the target accuracy (decided on the check pixels, then the whole measurement once).
  int chooseSplit(double accuracy) {
    const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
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
      if (refine <= 0.5 * accuracy || 2 * split > kMaxSplit ||
          g.viewCount() * W * H * static_cast<size_t>(4 * split * split) > (size_t{1} << 28))
        break;
      if (!quiet())
        fmt::print(
            stderr,
            "simulate: the exact integral's per-pixel error is {:.2g} % with pixels split {} x {}; "
            "splitting {} x {}\n",
            100 * refine, split, split, 2 * split, 2 * split);
    }
    return split;
  }

  // Monte Carlo on the same pixels: its relative RMS difference from the exact values and its
  // own noise, into out.
  void monteCarlo(const Simulator& sim, MeasuredSlides& out) const {
    std::vector<double> mc(picks.size()), mcVar(picks.size());
    parallelFor(0, static_cast<int64_t>(picks.size()), [&](int64_t p) {
      const auto [m, n, k, j] = picks[static_cast<size_t>(p)];
      const PixelEstimate e = sim.pixel(m, n, k, j, kCheckSamples, false);
      mc[static_cast<size_t>(p)] =
          (e.pos[0] + e.pos[1] + e.pos[2] - e.neg[0] - e.neg[1] - e.neg[2]) / 3;
      mcVar[static_cast<size_t>(p)] = e.variance;
    });
    double sq = 0, dMc = 0, var = 0;
    for (size_t p = 0; p < picks.size(); ++p) {
      sq += finer[p] * finer[p];
      dMc += (value[p] - mc[p]) * (value[p] - mc[p]);
      var += mcVar[p];
    }
    out.checkDifference = sq > 0 ? std::sqrt(dMc / sq) : 0;
    out.checkNoise = sq > 0 ? std::sqrt(var / sq) : 0;
    out.checkPixels = static_cast<int>(picks.size());
  }
};

}  // namespace

MeasuredSlides measureExact(const SlideProjector& projector, const SimulationSpec& spec,
                            const BasisPair& pair, const FilterModel& filter, const Simulator& sim,
                            std::chrono::steady_clock::time_point start) {
  const LightFieldGeometry& g = spec.geometry;
  const SeparableFilter sf = separableFilter(spec, pair, filter.slides);
  const std::shared_ptr<const ProjectorSlideTables> tables = projectorSlideTables(projector);
  MeasuredSlides out;
  out.geometry = g;
  ExactStats stats;
  ExactCheck check{projector, g, sf, tables.get(), {}, {}, {}, 0};
  check.pick(spec.seed);
  const int split = check.chooseSplit(spec.accuracy);
  out.pixelSplit = split;
  measureSlideProjectorExact(projector, g, sf, out.positive, out.negative, &stats, true, split,
                             tables.get());
  check.monteCarlo(sim, out);
  out.exact = true;
  out.relativeError =
      std::sqrt(check.refine * check.refine + stats.geometryError * stats.geometryError +
                stats.filterResidual * stats.filterResidual);
  out.hasNegative = spec.prefilter == Prefilter::Dual;
  if (filter.slides) {
    out.scalePositive = filter.slides->scalePositive;
    out.scaleNegative = filter.slides->scaleNegative;
  }
  const float invP = static_cast<float>(1 / out.scalePositive),
              invN = static_cast<float>(1 / out.scaleNegative);
  for (float& x : out.positive) x *= invP;
  for (float& x : out.negative) x *= invN;
  if (!out.hasNegative) std::fill(out.negative.begin(), out.negative.end(), 0.0f);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace luxfield::detail
