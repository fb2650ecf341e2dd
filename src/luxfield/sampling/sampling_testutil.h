// Light fields and independent integrals shared by the sampling tests.
#pragma once

#include <vector>

#include "luxfield/lightfield/lightfield.h"
#include "luxfield/lightfield/nonnegative.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/util/quadrature.h"
#include "luxfield/util/rng.h"

namespace luxfield::testing {

inline LightFieldGeometry smallGeometry(int sw = 1, int sh = 1) {
  LightFieldGeometry g;
  g.zS = 0.02;
  g.d = 0.03;
  g.Nu = 5;
  g.Nv = 4;
  g.du = g.dv = 2e-3;
  g.W = 12;
  g.H = 10;
  g.ds = g.dt = 1e-3;
  g.sw = sw;
  g.sh = sh;
  return g;
}

enum class Kind { Beam, RandomGrey, Negative, NonNegative };

// Beam: a tilted Gaussian beam in the span (grey, >= 0). RandomGrey: independent positive
// coefficients. Negative: coloured, about a quarter of the coefficients negative. NonNegative: the
// non-negative field of Negative (nonnegative.h), what every consumer reads of it.
inline LightField testLightField(Kind kind, const std::string& basis = "bellq", int sw = 1,
                                 int sh = 1, StorageKind storage = StorageKind::Float32) {
  const LightFieldGeometry g = smallGeometry(sw, sh);
  LightFieldInfo info;
  info.basis = basis;
  info.dualSpec = makeBasis(basis).defaultDualSpec();
  if (kind == Kind::Beam)
    return makeSpanLightField(g, info, beamCoefficients(4e-3, 0.25, g.d, 0.08, -0.05), storage);
  if (kind == Kind::NonNegative)
    return makeNonNegative(testLightField(Kind::Negative, basis, sw, sh, storage));
  Rng rng(kind == Kind::RandomGrey ? 7 : 11);
  std::vector<float> views(g.viewCount() * g.pixelsPerView() * 3);
  for (size_t i = 0; i < views.size(); i += 3) {
    const double base = rng.uniform();
    if (kind == Kind::RandomGrey) {
      views[i] = views[i + 1] = views[i + 2] = static_cast<float>(0.05 + base);
    } else {
      const double sign = rng.uniform() < 0.25 ? -0.4 : 1.0;
      for (size_t c = 0; c < 3; ++c)
        views[i + c] = static_cast<float>(sign * (0.05 + base) * (0.6 + 0.4 * rng.uniform()));
    }
  }
  return LightField(g, info, views, storage);
}

// The integral over grid-unit interval [a, b] of f(gu) times the fraction of M-pixel [p0, p1]
// (metres) covered by [u + d x0, u + d x1], u = uView(0) + gu du: the pixel-overlap length is
// piecewise linear in gu, so splitting at its kinks and at f's breaks makes Gauss exact for
// polynomial f.
inline double axisOverlap(const std::function<double(double)>& f, const std::vector<double>& breaks,
                          double a, double b, double u0, double du, double d, double p0, double p1,
                          double x0, double x1) {
  std::vector<double> cuts = breaks;
  for (double p : {p0, p1})
    for (double x : {x0, x1}) cuts.push_back((p - d * x - u0) / du);
  auto overlap = [&](double gu) {
    const double u = u0 + gu * du;
    const double lo = std::max(p0, u + d * x0), hi = std::min(p1, u + d * x1);
    return f(gu) * std::max(0.0, hi - lo) / (p1 - p0);
  };
  return integratePiecewise(overlap, a, b, cuts, 4);
}

}  // namespace luxfield::testing
