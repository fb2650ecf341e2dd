// The exact slide-projector integral against Monte Carlo with 2^20 samples per pixel (its own
// error ~0.2 %) at the paper's pixel size (0.18 mm), on views inside the lens disc and across its
// edge: the difference must be Monte Carlo's noise alone, within 0.25 %.
#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/acquire/simulate.h"

namespace luxfield {

TEST(ProjectorExactStat, AgreesWithMonteCarloAtThePapersPixelSize) {
  const auto lum = makeLuminaire("slide-projector");
  for (const auto& [u, v] :
       {std::pair{0.0, 0.0}, std::pair{-0.019, 0.006}, std::pair{0.014, -0.016}}) {
    SimulationSpec spec;
    LightFieldGeometry& g = spec.geometry;
    g.zS = 0.02;
    g.d = 0.035;
    g.Nu = g.Nv = 1;
    g.du = g.dv = 5.068e-3 / 4;
    g.centre = {u, v};
    g.mCentre = {u + 0.004, v - 0.003};  // off-axis pixels, as the sensor's
    g.W = g.H = 8;
    g.ds = g.dt = 27.15e-3 / 150;
    g.sw = g.sh = 0;
    spec.integrator = Integrator::Exact;
    const MeasuredSlides exact = measureSlides(*lum, spec);
    EXPECT_EQ(exact.pixelSplit, 1);
    spec.integrator = Integrator::MonteCarlo;
    spec.accuracy = 1e-9;
    spec.maxSamplesPerPixel = 1 << 20;
    const MeasuredSlides mc = measureSlides(*lum, spec);
    double num = 0, den = 0;
    for (size_t i = 0; i < exact.positive.size(); ++i) {
      const double a =
          exact.scalePositive * exact.positive[i] - exact.scaleNegative * exact.negative[i];
      const double b = mc.scalePositive * mc.positive[i] - mc.scaleNegative * mc.negative[i];
      num += (a - b) * (a - b);
      den += b * b;
    }
    const double diff = std::sqrt(num / den);
    RecordProperty("difference", std::to_string(diff));
    EXPECT_LT(diff, std::sqrt(mc.relativeError * mc.relativeError * 1.5 + 0.0025 * 0.0025))
        << u << " " << v << ": Monte Carlo's own error " << mc.relativeError;
    std::printf("view (%g, %g) mm: exact - Monte Carlo %.3f %%, Monte Carlo's own error %.3f %%\n",
                1e3 * u, 1e3 * v, 100 * diff, 100 * mc.relativeError);
  }
}

}  // namespace luxfield
