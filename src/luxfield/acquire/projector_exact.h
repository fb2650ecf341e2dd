// The exact measurement of the thin-lens slide projector (luminaire/projector.h) in either setup:
// no Monte Carlo, so the paper's 41 x 41-view configuration is simulated to well below 0.5 % in
// well under two minutes (Monte Carlo needs ~10^4 samples per pixel there: every pixel of every
// view averages ~10^4 slide pixels through the filter).
//
// Along each axis every quantity of a ray from u on S to s on M is affine in (u, s): its slide
// cell xi = Au u + As s + B (the thin lens images the slide onto the focus plane), its lens point
// q = beta u - zeta s. For view (m, n) and pixel (k, j) (filter-local x = u - u_m, sigma = s - s_k
// over the pixel) Eq. 5 is
//
//   E = (1 / A_pixel) integral T(x, y) Lb S(xi_x, xi_y) [|q| <= R] d^2 / (d^2 + a^2 + b^2)^2,
//
// a = s - u, b = t - v. Three facts make it a short sum of exact one-dimensional integrals:
//  1. The filter is a sum of separable terms T = sum_r X_r(x) Y_r(y), constant on intervals: the
//     singular value decomposition of the printed slides' sum and difference (rank 1 each, the
//     quantization left over is reported), the ideal dual's |phi| |phi| and phi phi, the box or
//     the pinhole.
//  2. The geometry term is separable through an exponential sum 1 / z^2 = sum_i w_i e^{-t_i z}
//     (util/quadrature.h, positive weights, relative error ~1e-7), z = d^2 + a^2 + b^2.
//  3. The slide is piecewise constant: averaged over the pixel (a box of |As| ds cells in xi) and
//     integrated over a filter interval, it is a difference of its double cumulative sum, exact.
// So E = Lb sum_{r, i} w_i sum_rows Y-weight(row) * X-row-integral(row), each factor an exact
// integral along one axis. The aperture clips a filter that straddles its edge: the row
// integral is then taken over the chord of the lens disc at the row's centre, from the row's
// cumulative table. Left out, and measured by the tests against Monte Carlo: the variation of the
// geometry term over one pixel (first order cancels) and the aperture edge's motion over one
// pixel (zeta ds, 0.07 mm on S in the paper's setup A) and across one slide row.
#pragma once

#include <memory>
#include <vector>

#include "luxfield/acquire/simulate.h"
#include "luxfield/basis/dual.h"
#include "luxfield/basis/filters.h"
#include "luxfield/luminaire/projector.h"

namespace luxfield {

// A filter as a sum of separable terms, each constant on the intervals of its axes.
struct SeparableFilter {
  std::vector<double> edgesX, edgesY;  // filter-local metres, increasing
  struct Term {
    std::vector<double> x, y;  // value per interval (x: edgesX.size() - 1 values)
    // The term's share of the positive and of the negative slide's irradiance. A dual filter is
    // written as its two slides' sum (P + N, shares 1/2 and 1/2) and difference (P - N, shares
    // 1/2 and -1/2): rank 1 each for the ideal dual (|phi| |phi| and phi phi), where the slides
    // themselves are rank 2 each (phi+ phi+ + phi- phi-, phi+ phi- + phi- phi+), so half the terms.
    double toPositive = 1, toNegative = 0;
  };
  std::vector<Term> terms;
  double residual = 0;  // relative Frobenius norm of what the terms leave out (printed slides)
};

// The prefilter of `spec` as separable terms, with the printed slides' scale factors in them
// (so that the positive and negative parts are what measureSlides' positive and negative hold
// before it divides the scale factors out).
SeparableFilter separableFilter(const SimulationSpec& spec, const BasisPair& pair,
                                const FilterSlides* slides);

struct ExactStats {
  int geometryTerms = 0;
  double geometryError = 0;  // maximum relative error of the exponential sum
  int filterTerms = 0;
  double filterResidual = 0;
  int64_t inside = 0, clipped = 0, outside = 0;  // pixel-views by where the aperture edge falls
};

// The slide's rows (radiance times transmittance) and their cumulative sums, which every exact
// measurement of a projector reads: made once and passed to each of many small measurements
// (the simulator's check pixels) rather than made again for each.
struct ProjectorSlideTables;
std::shared_ptr<const ProjectorSlideTables> projectorSlideTables(const SlideProjector& projector);

// Every view's irradiance through the positive and the negative part ([view][row][col][rgb] as
// LightField's views). `split` > 1 integrates every pixel as split x split smaller ones (what the
// per-pixel approximations cost falls roughly as 1 / split^2). Fails for a geometry it does not
// cover (the filter behind the lens). `tables`: the projector's, made by projectorSlideTables
// (made here when null).
void measureSlideProjectorExact(const SlideProjector& projector, const LightFieldGeometry& g,
                                const SeparableFilter& filter, std::vector<float>& pos,
                                std::vector<float>& neg, ExactStats* stats = nullptr,
                                bool showProgress = true, int split = 1,
                                const ProjectorSlideTables* tables = nullptr);

}  // namespace luxfield
