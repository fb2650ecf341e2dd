// The dual filter (or box, or the printed slides) as a short sum of separable terms f(x) g(y),
// each term's 1D functions on the filter's intervals: what the exact projector integral
// (projector_exact.cpp) integrates in closed form per axis. The terms come from an SVD of the
// filter's 2D table; what they leave out is its residual.
#include "luxfield/acquire/projector_exact.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "luxfield/util/error.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {

SeparableFilter separableFilter(const SimulationSpec& spec, const BasisPair& pair,
                                const FilterSlides* slides) {
  const LightFieldGeometry& g = spec.geometry;
  SeparableFilter f;
  auto uniform = [](double lo, double hi, int n) {
    std::vector<double> e(static_cast<size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) e[static_cast<size_t>(i)] = lo + (hi - lo) * i / n;
    return e;
  };
  switch (spec.prefilter) {
    case Prefilter::Pinhole: {
      // A point, weighted by du dv: one interval too narrow to see anything across it.
      const double eu = 1e-6 * g.du, ev = 1e-6 * g.dv;
      f.edgesX = {-eu, eu};
      f.edgesY = {-ev, ev};
      f.terms.push_back({{g.du / (2 * eu)}, {g.dv / (2 * ev)}});
      return f;
    }
    case Prefilter::Box: {
      f.edgesX = uniform(-0.5 * g.du, 0.5 * g.du, 64);
      f.edgesY = uniform(-0.5 * g.dv, 0.5 * g.dv, 64);
      f.terms.push_back({std::vector<double>(64, 1.0), std::vector<double>(64, 1.0)});
      return f;
    }
    case Prefilter::Dual:
      break;
  }
  if (!slides) {
    // The ideal signed dual phi(x) phi(y): its slides' sum |phi| |phi| and difference phi phi
    // (positive part phi+ phi+ + phi- phi-, negative part phi+ phi- + phi- phi+), on intervals
    // of 1/64 grid step (the dual's knots among the edges).
    const auto [lo, hi] = pair.dual.phiDual.support();
    const int n = static_cast<int>(std::lround((hi - lo) * 64));
    f.edgesX = uniform(lo * g.du, hi * g.du, n);
    f.edgesY = uniform(lo * g.dv, hi * g.dv, n);
    std::vector<double> value(static_cast<size_t>(n)), magnitude(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      value[static_cast<size_t>(i)] = pair.dual.phiDual(lo + (hi - lo) * (i + 0.5) / n);
      magnitude[static_cast<size_t>(i)] = std::abs(value[static_cast<size_t>(i)]);
    }
    f.terms = {{magnitude, magnitude, 0.5, 0.5}, {value, value, 0.5, -0.5}};
    return f;
  }
  // Printed slides: the singular value decomposition of their sum P + N and their difference
  // P - N (rank 1 each but for the quantization, where P and N are rank 2 each), as many terms
  // (up to 4 each) as it takes to leave less than 1e-4 of its norm. What is left is the
  // quantization (16-bit: ~1e-5, white, so its effect on a measurement averages down further);
  // film's coarser levels leave more, and the residual is reported (relative to |P + N|^2 +
  // |P - N|^2 = 2 (|P|^2 + |N|^2), the same share of P and N).
  const int n = slides->side;
  const double w = slides->dualWidth;
  f.edgesX = uniform(-w / 2, w / 2, n);
  f.edgesY = f.edgesX;
  double leftSq = 0, totalSq = 0;
  for (const bool difference : {false, true}) {
    const double sign = difference ? -1 : 1;
    Eigen::MatrixXd M(n, n);  // (row from the top, column)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        M(r, c) = slides->scalePositive * slides->positive.at(c, r) +
                  sign * slides->scaleNegative * slides->negative.at(c, r);
    const Eigen::BDCSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double norm2 = sv.squaredNorm();
    totalSq += norm2;
    if (!(norm2 > 0)) continue;
    double kept = 0;
    for (int k = 0; k < std::min<int>(4, static_cast<int>(sv.size())); ++k) {
      if (1 - kept / norm2 < 1e-8) break;
      SeparableFilter::Term t;
      t.toPositive = 0.5;
      t.toNegative = 0.5 * sign;
      const double root = std::sqrt(sv(k));
      t.x.resize(static_cast<size_t>(n));
      t.y.resize(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        t.x[static_cast<size_t>(i)] = root * svd.matrixV()(i, k);
        t.y[static_cast<size_t>(i)] =
            root * svd.matrixU()(n - 1 - i, k);  // interval i from the bottom
      }
      f.terms.push_back(std::move(t));
      kept += sv(k) * sv(k);
    }
    leftSq += std::max(0.0, norm2 - kept);
  }
  f.residual = totalSq > 0 ? std::sqrt(leftSq / totalSq) : 0;
  return f;
}

}  // namespace luxfield
