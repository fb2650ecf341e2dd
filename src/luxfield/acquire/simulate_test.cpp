// Simulated acquisition: exact measurement of a light field in the basis span, flux against the
// luminaire's own forward light, Setup A = Setup B for matching geometry, and the printed
// positive/negative split invisible in the result.
#include "luxfield/acquire/simulate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/acquire/acquire_testutil.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/error.h"

namespace luxfield {
namespace {

using testing::relativeL2;
using testing::SpanLuminaire;

using testing::smallGeometry;

// 7 x 7 views 4 mm apart of 24 x 24 pixels of 1 mm, 30 mm behind S, S 5 mm before the Mag-Lite.
LightFieldGeometry magliteGeometry() {
  LightFieldGeometry g;
  g.zS = 0.005;
  g.d = 0.03;
  g.Nu = g.Nv = 7;
  g.du = g.dv = 4e-3;
  g.W = g.H = 24;
  g.ds = g.dt = 1e-3;
  g.sw = g.sh = 4;
  return g;
}

}  // namespace

TEST(Simulate, ALightFieldInTheBasisSpanIsMeasuredExactly) {
  const LightFieldGeometry g = smallGeometry();
  const SpanLuminaire lum(
      makeSpanLightField(g, {}, beamCoefficients(4e-3, 0.15, g.d, 0.05, -0.03)));
  SimulationSpec spec;
  spec.geometry = g;
  spec.idealFilter = true;
  spec.accuracy = 0.01;
  spec.maxSamplesPerPixel = 4096;
  SimulationReport report;
  const LightField measured = simulate(lum, spec, &report);
  RecordProperty("sampling_error", std::to_string(report.relativeError));
  // Exact up to the sampling error, which the simulator estimates correctly.
  EXPECT_LT(report.relativeError, 0.01);
  const double actual = relativeL2(measured.viewData(), lum.lightField().viewData());
  EXPECT_LT(actual, 1.5 * report.relativeError + 1e-4);
  EXPECT_GT(actual, 0.5 * report.relativeError);
  // Provenance and metadata travel with the data.
  EXPECT_EQ(measured.info().prefilter, Prefilter::Dual);
  EXPECT_EQ(measured.info().provenance["simulator"]["setup"], "A");
}

// The parameter error simulate refuses `spec` with (empty parameter when it accepts it).
static ParameterError parameterErrorOf(const Luminaire& lum, const SimulationSpec& spec) {
  try {
    (void)simulate(lum, spec);
  } catch (const ParameterError& e) {
    return e;
  }
  return ParameterError("", "accepted");
}

// The library names the quantity in its own terms, not a CLI flag (the CLI maps it: --max-samples).
TEST(Simulate, BadParametersNameTheQuantityNotAFlag) {
  const LightFieldGeometry g = smallGeometry();
  const SpanLuminaire lum(
      makeSpanLightField(g, {}, beamCoefficients(4e-3, 0.15, g.d, 0.05, -0.03)));
  SimulationSpec spec;
  spec.geometry = g;
  spec.maxSamplesPerPixel = 8;
  const ParameterError samples = parameterErrorOf(lum, spec);
  EXPECT_EQ(samples.parameter(), "max samples per pixel");
  EXPECT_EQ(std::string(samples.what()), "max samples per pixel: at least 16");
  spec.maxSamplesPerPixel = 64;
  spec.accuracy = 2;
  const ParameterError accuracy = parameterErrorOf(lum, spec);
  EXPECT_EQ(accuracy.parameter(), "accuracy");
  EXPECT_EQ(std::string(accuracy.what()).find("--"), std::string::npos) << accuracy.what();
}

TEST(Simulate, FluxEqualsTheLuminairesLightThroughTheMeasuredRegion) {
  // Eq. 10 of the simulated light field against the luminaire's own forward photons, each
  // weighted by sum_mn T_mn(u) [s in window mn]: the flux the views measured.
  const auto lum = makeLuminaire("maglite");
  const LightFieldGeometry g = magliteGeometry();
  SimulationSpec spec;
  spec.geometry = g;
  spec.idealFilter = true;
  spec.maxSamplesPerPixel = 256;
  SimulationReport report;
  const LightField lf = simulate(*lum, spec, &report);
  const double simulated = lf.totalFlux()[1];

  const BasisPair pair = makeBasisPair("bellq");
  Rng rng(3);
  double sum = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    const auto ray = lum->sample(rng);
    if (!ray) continue;
    const TwoPlaneRay r = toTwoPlane(g, ray->origin, ray->direction);
    const int K = static_cast<int>(std::floor((r.s - g.s0()) / g.ds)),
              J = static_cast<int>(std::floor((r.t - g.t0()) / g.dt));
    double w = 0;
    for (int nn = 0; nn < g.Nv; ++nn)
      for (int m = 0; m < g.Nu; ++m) {
        const int k = K - g.offsetS(m), j = J - g.offsetT(nn);
        if (k < 0 || k >= g.W || j < 0 || j >= g.H) continue;
        w += pair.dual.phiDual((r.u - g.uView(m)) / g.du) *
             pair.dual.phiDual((r.v - g.vView(nn)) / g.dv);
      }
    sum += w * ray->power[1];
  }
  const double forward = sum / n;
  ASSERT_GT(forward, 0);
  EXPECT_NEAR(simulated / forward, 1, 0.02 + 3 * report.relativeError);
}

TEST(Simulate, SetupsAAndBAgreeForMatchingGeometry) {
  const LightFieldGeometry g = smallGeometry();
  const SpanLuminaire lum(makeSpanLightField(g, {}, beamCoefficients(4e-3, 0.15, g.d)));
  SimulationSpec a;
  a.geometry = g;
  a.idealFilter = true;
  a.maxSamplesPerPixel = 64;
  SimulationSpec b = a;
  b.setup = Setup::B;
  b.cameraDistance = 0.02;  // strong cos^4 vignetting, removed by the calibration
  const LightField la = simulate(lum, a), lb = simulate(lum, b);
  EXPECT_LT(relativeL2(lb.viewData(), la.viewData()), 1e-6);
  EXPECT_EQ(lb.info().provenance["simulator"]["setup"], "B");
}

TEST(Simulate, PositiveNegativeSplitIsInvisible) {
  const LightFieldGeometry g = smallGeometry();
  const SpanLuminaire lum(makeSpanLightField(g, {}, beamCoefficients(4e-3, 0.15, g.d)));
  SimulationSpec ideal;
  ideal.geometry = g;
  ideal.idealFilter = true;
  ideal.maxSamplesPerPixel = 256;
  SimulationSpec printed = ideal;
  printed.idealFilter = false;
  printed.printDpi = 4000;  // 8 mm filter: 1260 pixels
  const LightField li = simulate(lum, ideal), lp = simulate(lum, printed);
  EXPECT_LT(relativeL2(lp.viewData(), li.viewData()), 2e-3);
  EXPECT_EQ(lp.info().provenance["simulator"]["printedSlides"], true);
}

TEST(Simulate, NoiseIsSeededAndMedianBelongsToSetupB) {
  const LightFieldGeometry g = smallGeometry();
  const SpanLuminaire lum(makeSpanLightField(g, {}, beamCoefficients(4e-3, 0.15, g.d)));
  SimulationSpec s;
  s.geometry = g;
  s.idealFilter = true;
  s.maxSamplesPerPixel = 64;
  const LightField clean = simulate(lum, s);
  s.noise.enabled = true;
  const LightField n1 = simulate(lum, s), n2 = simulate(lum, s);
  EXPECT_EQ(n1.viewData(), n2.viewData());  // same seed, same noise
  const double err = relativeL2(n1.viewData(), clean.viewData());
  EXPECT_GT(err, 1e-4);
  EXPECT_LT(err, 0.1);
  s.noise.median5x5 = true;
  EXPECT_THROW(simulate(lum, s), Error);  // Setup A has no screen
  s.setup = Setup::B;
  const LightField med = simulate(lum, s);
  EXPECT_NE(med.viewData(), n1.viewData());
}

// Forward photon splatting against backward Monte Carlo on the same measurement (the Mag-Lite,
// printed dual and the box): the two agree within their combined noise, the forward estimate's
// own error figure is honest (two seeds differ by sqrt(2) times it), a seed gives the same data.
TEST(Simulate, ForwardPhotonsAgreeWithBackwardMonteCarloAndEstimateTheirError) {
  const auto lum = makeLuminaire("maglite");
  const LightFieldGeometry g = magliteGeometry();
  for (Prefilter pre : {Prefilter::Dual, Prefilter::Box}) {
    SCOPED_TRACE(toString(pre));
    SimulationSpec spec;
    spec.geometry = g;
    spec.prefilter = pre;
    spec.basis = pre == Prefilter::Dual ? "bellq" : "hat";
    spec.accuracy = 0.03;
    spec.maxSamplesPerPixel = 1024;
    SimulationReport rb, rf1, rf2;
    const LightField backward = simulate(*lum, spec, &rb);
    spec.integrator = Integrator::Forward;
    const LightField f1 = simulate(*lum, spec, &rf1);
    EXPECT_GT(rf1.photons, 0);
    EXPECT_LT(rf1.relativeError, 0.031);
    EXPECT_EQ(f1.info().provenance["simulator"]["integrator"], "forward");
    const LightField again = simulate(*lum, spec);
    EXPECT_EQ(relativeL2(again.viewData(), f1.viewData()), 0.0);
    spec.seed = 2;
    const LightField f2 = simulate(*lum, spec, &rf2);
    const double spread = relativeL2(f1.viewData(), f2.viewData()) / std::sqrt(2.0);
    EXPECT_GT(spread, 0.6 * rf1.relativeError);
    EXPECT_LT(spread, 1.6 * rf1.relativeError);
    const double diff = relativeL2(f1.viewData(), backward.viewData());
    EXPECT_LT(diff, 2.5 * std::hypot(rf1.relativeError, rb.relativeError) + 2e-3);
  }
  SimulationSpec pin;
  pin.geometry = g;
  pin.prefilter = Prefilter::Pinhole;
  pin.integrator = Integrator::Forward;
  EXPECT_THROW(simulate(*lum, pin), Error);
}

}  // namespace luxfield
