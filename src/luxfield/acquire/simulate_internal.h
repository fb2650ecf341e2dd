// The simulator's shared parts (simulate.cpp, simulate_exact.cpp, simulate_forward.cpp; not an
// interface): the filter as the estimators see it, backward Monte Carlo per pixel, where forward
// photons come from, and the exact and forward measurements.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "luxfield/acquire/projector_exact.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/basis/filters.h"
#include "luxfield/util/qmc.h"
#include "luxfield/util/rng.h"

namespace luxfield::detail {

constexpr int kReplicates = 4;

// The transmittance of one view's filter, centred at the origin (metres): positive and negative
// parts with their scale factors, T = pos - neg.
struct FilterModel {
  Prefilter kind;
  double du, dv, halfU, halfV;
  const PiecewisePolynomial* dual = nullptr;  // ideal dual
  const FilterSlides* slides = nullptr;       // printed dual
  double integralPos = 0, integralNeg = 0;    // of pos and neg over the filter, m^2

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
    if (t >= 0)
      pos = t;
    else
      neg = -t;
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
    const size_t i =
        std::min(density.size() - 1, static_cast<size_t>(std::max<long>(0, it - cdf.begin() - 1)));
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
  //   E = I T f(centre) + integral T (f - f(centre)):  no variance when f is constant over the
  //   filter.
  PixelEstimate pixel(int m, int n, int k, int j, int samples, bool controlVariate) const {
    const double um = g_.uView(m), vn = g_.vView(n);
    const double sk = g_.s0() + (g_.offsetS(m) + k) * g_.ds,
                 tj = g_.t0() + (g_.offsetT(n) + j) * g_.dt;
    const double d = g_.d, d2 = d * d;
    const uint64_t id = ((static_cast<uint64_t>(n) * g_.Nu + m) * g_.H + j) * g_.W + k;
    PixelEstimate e{};
    double repMean[kReplicates];
    const double filterArea = 4 * f_.halfU * f_.halfV;
    const bool importance = f_.kind == Prefilter::Dual;
    for (int rep = 0; rep < kReplicates; ++rep) {
      const R4Sequence seq(
          mixBits(s_.seed ^ mixBits(id * kReplicates + static_cast<uint64_t>(rep))));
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

// A measurement of spec's geometry before any value is in it: whether it has a negative part (the
// dual prefilter) and the printed slides' scale factors (1 and 1 without slides).
inline MeasuredSlides emptyMeasurement(const SimulationSpec& spec, const FilterModel& filter) {
  MeasuredSlides out;
  out.geometry = spec.geometry;
  out.hasNegative = spec.prefilter == Prefilter::Dual;
  if (filter.slides) {
    out.scalePositive = filter.slides->scalePositive;
    out.scaleNegative = filter.slides->scaleNegative;
  }
  return out;
}

// The exact integral for the slide projector, with its checks (simulate_exact.cpp).
MeasuredSlides measureExact(const SlideProjector& projector, const SimulationSpec& spec,
                            const BasisPair& pair, const FilterModel& filter, const Simulator& sim,
                            std::chrono::steady_clock::time_point start);
// Forward photon splatting (simulate_forward.cpp).
MeasuredSlides measureForward(const PhotonSource& source, const SimulationSpec& spec,
                              const FilterModel& filter,
                              std::chrono::steady_clock::time_point start);

}  // namespace luxfield::detail
