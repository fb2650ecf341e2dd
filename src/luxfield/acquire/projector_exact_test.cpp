// The exact slide-projector integral against Monte Carlo on the same measurement (an independent
// answer: Eq. 5 sampled through the luminaire's own radiance), where the aperture edge cuts the
// filter and where it does not, in both setups and for every prefilter; the separable filter
// reproduces the printed slides; the exponential sum of the geometry term.
#include "luxfield/acquire/projector_exact.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {
namespace {

// The paper's setup A around one view at (u, v): 6 x 4 pixels of 1.5 mm, a third of its sensor
// (pixels this large make the exact integral split them, as larger ones do).
LightFieldGeometry oneView(double u, double v, double d = 0.035, double pixel = 1.5e-3) {
  LightFieldGeometry g;
  g.zS = 0.02;
  g.d = d;
  g.Nu = g.Nv = 1;
  g.du = g.dv = 5.068e-3 / 4;
  g.centre = {u, v};
  g.mCentre = {u, v};
  g.W = 6;
  g.H = 4;
  g.ds = g.dt = pixel;
  g.sw = g.sh = 0;
  return g;
}

struct Comparison {
  double difference = 0, noise = 0;  // relative RMS: exact - Monte Carlo, and Monte Carlo's own
  double bias = 0;                   // sum(exact - mc) / sum(mc)
};

Comparison compare(const Luminaire& lum, SimulationSpec spec, int samples) {
  spec.integrator = Integrator::Exact;
  const MeasuredSlides exact = measureSlides(lum, spec);
  spec.integrator = Integrator::MonteCarlo;
  spec.accuracy = 1e-9;  // always the maximum
  spec.maxSamplesPerPixel = samples;
  const MeasuredSlides mc = measureSlides(lum, spec);
  double num = 0, den = 0, sum = 0, sumMc = 0;
  for (size_t i = 0; i < exact.positive.size(); ++i) {
    const double a =
        exact.scalePositive * exact.positive[i] - exact.scaleNegative * exact.negative[i];
    const double b = mc.scalePositive * mc.positive[i] - mc.scaleNegative * mc.negative[i];
    num += (a - b) * (a - b);
    den += b * b;
    sum += a - b;
    sumMc += b;
  }
  return {std::sqrt(num / den), mc.relativeError, sum / sumMc};
}

}  // namespace

TEST(ProjectorExact, ExponentialSumOfTheGeometryTerm) {
  for (const auto& [z0, z1] :
       {std::pair{1.2e-3, 1.7e-3}, std::pair{0.5625, 1.3}, std::pair{1.0, 10.0}}) {
    const ExpSum e = inverseSquareExpSum(z0, z1, 1e-6);
    EXPECT_LT(e.maxRelativeError, 1e-6) << z0 << " " << z1;
    for (double w : e.w) EXPECT_GT(w, 0);
    for (double z : {z0, 0.3 * z0 + 0.7 * z1, z1})
      EXPECT_NEAR(e(z) * z * z, 1, 1.01 * e.maxRelativeError);
  }
  // Gauss-Laguerre: integral of x e^-x x^2 = 3! with 2 nodes (degree 3 exact).
  const QuadratureRule r = gaussLaguerre(2, 1);
  double s = 0;
  for (size_t i = 0; i < r.nodes.size(); ++i) s += r.weights[i] * r.nodes[i] * r.nodes[i];
  EXPECT_NEAR(s, 6, 1e-12);
}

TEST(ProjectorExact, SeparableTermsRebuildThePrintedSlides) {
  SimulationSpec spec;
  spec.geometry = oneView(0, 0);
  const BasisPair pair = makeBasisPair("bellq");
  const FilterSlides slides = makeFilterSlides(pair, {.dualWidth = 5.068e-3, .dpi = 1016});
  const SeparableFilter f = separableFilter(spec, pair, &slides);
  // The slides are rank 2 each (phi+ phi+ + phi- phi-, phi+ phi- + phi- phi+); their sum and
  // difference, |phi| |phi| and phi phi, rank 1 each.
  EXPECT_EQ(f.terms.size(), 2u);
  EXPECT_LT(f.residual, 1e-4);
  const int n = slides.side;
  double worst = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      double p = 0, q = 0;
      for (const auto& t : f.terms) {
        p += t.toPositive * t.x[static_cast<size_t>(c)] * t.y[static_cast<size_t>(n - 1 - r)];
        q += t.toNegative * t.x[static_cast<size_t>(c)] * t.y[static_cast<size_t>(n - 1 - r)];
      }
      worst = std::max(worst, std::abs(p - slides.scalePositive * slides.positive.at(c, r)));
      worst = std::max(worst, std::abs(q - slides.scaleNegative * slides.negative.at(c, r)));
    }
  EXPECT_LT(worst, 1e-3 * slides.scalePositive);
}

// Views at the centre (the filter inside the lens disc), near the edge (the disc's edge cuts the
// filter for some pixels) and outside it; the dual printed at 1016 dpi.
TEST(ProjectorExact, AgreesWithMonteCarloInsideAndAcrossTheApertureEdge) {
  const auto lum = makeLuminaire("slide-projector");
  for (const auto& [u, v] :
       {std::pair{0.0, 0.0}, std::pair{-0.0155, 0.004}, std::pair{0.011, -0.0125}}) {
    SimulationSpec spec;
    spec.geometry = oneView(u, v);
    const Comparison c = compare(*lum, spec, 1 << 15);
    RecordProperty("difference", std::to_string(c.difference));
    // Monte Carlo's own error is ~0.5 %; the exact integral adds nothing visible to it.
    EXPECT_LT(c.difference, 1.5 * c.noise + 1e-3) << u << " " << v << " noise " << c.noise;
    EXPECT_LT(std::abs(c.bias), 3 * c.noise / std::sqrt(24.0) + 1e-3) << u << " " << v;
  }
}

TEST(ProjectorExact, AgreesWithMonteCarloForEveryPrefilterAndInSetupB) {
  const auto lum = makeLuminaire("slide-projector");
  for (const Prefilter p : {Prefilter::Box, Prefilter::Pinhole, Prefilter::Dual}) {
    SimulationSpec spec;
    spec.geometry = oneView(-0.012, 0.006);
    spec.prefilter = p;
    spec.basis = p == Prefilter::Dual ? "bellq" : "hat";
    spec.idealFilter = p == Prefilter::Dual;  // the ideal signed dual, on its own path
    const Comparison c = compare(*lum, spec, 1 << 15);
    EXPECT_LT(c.difference, 1.5 * c.noise + 1e-3) << toString(p) << " noise " << c.noise;
  }
  // Setup B: the screen 750 mm behind S, pixels of 20 mm.
  SimulationSpec spec;
  spec.setup = Setup::B;
  spec.geometry = oneView(0.008, 0.0, 0.75, 0.02);
  const Comparison c = compare(*lum, spec, 1 << 15);
  EXPECT_LT(c.difference, 1.5 * c.noise + 1e-3) << "setup B noise " << c.noise;
}

TEST(ProjectorExact, AutoPicksItForTheProjectorOnlyAndExactRefusesOthers) {
  SimulationSpec spec;
  spec.geometry = oneView(0, 0);
  SimulationReport report;
  simulate(*makeLuminaire("slide-projector"), spec, &report);
  EXPECT_TRUE(report.exact);
  EXPECT_LT(report.relativeError, 0.5 * spec.accuracy);  // where the pixel splitting stops
  EXPECT_GT(report.checkPixels, 0);
  spec.integrator = Integrator::Exact;
  EXPECT_THROW(simulate(*makeLuminaire("maglite"), spec), Error);
  EXPECT_THROW(parseIntegrator("quadrature"), Error);
}

// Setup B with the screen at and near the focus plane, a 20 mm lens and filters of 4 mm, the view
// where the lens edge cuts them: there a slide row covers much of the filter (the ray's slide
// point barely moves with u), so the lens chord must follow the filter's y within the row (one
// chord per row was 22 % off at d = 0.9 m).
TEST(ProjectorExact, AgreesWithMonteCarloWhereTheApertureCutsTheFilterNearFocus) {
  const auto lum = makeLuminaire("slide-projector", {{"aperture", 0.02}});
  for (const double d : {0.9, 0.98}) {
    SimulationSpec spec;
    spec.setup = Setup::B;
    spec.geometry = oneView(0.008, 0.0, d, 0.004);
    spec.geometry.du = spec.geometry.dv = 0.004;
    spec.idealFilter = true;
    const Comparison c = compare(*lum, spec, 1 << 14);
    EXPECT_LT(c.difference, 1.5 * c.noise + 1e-3) << "d " << d << " noise " << c.noise;
    EXPECT_LT(std::abs(c.bias), 3 * c.noise / std::sqrt(24.0) + 1e-3) << "d " << d;
  }
}

}  // namespace luxfield
