// The photometric summary on far fields whose answers are computed by hand.
#include "luxfield/photometry/summary.h"
#include "luxfield/photometry/polar_diagram.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/util/math.h"

namespace luxfield {

// I = I0 cos(gamma) below the horizon, the same in every plane: the maximum I0 at nadir, the
// 50 % and 10 % directions at acos(0.5) = 60 and acos(0.1) = 84.26 degrees each side (beam 120,
// field 168.52 degrees in both planes), flux pi I0, the first 10-degree band pi I0 sin^2(10),
// all of it downward, and a light output ratio of flux over the lamps' flux.
TEST(PhotometricSummary, ACosineDistributionByHand) {
  const double I0 = 500, toRad = kPi / 180;
  IesProfile p;
  for (double g = 0; g <= 180 + 1e-9; g += 0.5) p.vertical.push_back(g);
  p.horizontal = {0};
  for (double g : p.vertical) p.candela.push_back(g <= 90 ? I0 * std::cos(g * toRad) : 0);
  const PhotometricSummary s = photometricSummary(p, 2000);
  EXPECT_NEAR(s.maxIntensity, I0, 1e-9);
  EXPECT_NEAR(s.maxGamma, 0, 1e-9);
  for (const PlaneAngles& a : {s.c0c180, s.c90c270}) {
    EXPECT_NEAR(a.beam, 120, 0.05);
    EXPECT_NEAR(a.field, 2 * std::acos(0.1) / toRad, 0.05);
  }
  EXPECT_NEAR(s.flux, kPi * I0, 1e-3 * kPi * I0);
  EXPECT_NEAR(s.zonalFlux[0], kPi * I0 * std::pow(std::sin(10 * toRad), 2), 1e-3 * s.zonalFlux[0]);
  double sum = 0;
  for (double z : s.zonalFlux) sum += z;
  EXPECT_NEAR(sum, s.flux, 1e-3 * s.flux);
  EXPECT_NEAR(s.downwardFraction, 100, 1e-9);
  ASSERT_TRUE(s.lightOutputRatio.has_value());
  EXPECT_NEAR(*s.lightOutputRatio, 100 * s.flux / 2000, 1e-9);
  EXPECT_FALSE(photometricSummary(p).lightOutputRatio.has_value());
}

// A beam twice as wide across (C90-C270) as along (C0-C180): I = I0 exp(-(x^2 + (y/2)^2)) in the
// directions' tangent (x, y) = tan(gamma) (cos C, sin C); the 50 % points at tan = sqrt(ln 2) along
// and 2 sqrt(ln 2) across.
TEST(PhotometricSummary, ThePlanesHaveTheirOwnAngles) {
  const double I0 = 100, toRad = kPi / 180;
  IesProfile p;
  for (double g = 0; g <= 90 + 1e-9; g += 0.5) p.vertical.push_back(g);
  for (double h = 0; h <= 360 + 1e-9; h += 5) p.horizontal.push_back(h);
  for (double h : p.horizontal)
    for (double g : p.vertical) {
      const double t = std::tan(std::min(g, 89.9) * toRad), x = t * std::cos(h * toRad),
                   y = t * std::sin(h * toRad);
      p.candela.push_back(I0 * std::exp(-(x * x + y * y / 4)));
    }
  const PhotometricSummary s = photometricSummary(p);
  const double along = 2 * std::atan(std::sqrt(std::log(2.0))) / toRad,
               across = 2 * std::atan(2 * std::sqrt(std::log(2.0))) / toRad;
  EXPECT_NEAR(s.c0c180.beam, along, 0.2);
  EXPECT_NEAR(s.c90c270.beam, across, 0.2);
}

// A beam with a dark centre (a flashlight's ring: I = exp(-((gamma - 5) / 3)^2), 6 % of its
// maximum on the axis) is as wide as its outer 50 % directions, 2 (5 + 3 sqrt(ln 2)) degrees, not
// as one side of the ring (3 sqrt(ln 2)); its field angle likewise at 10 %.
TEST(PhotometricSummary, ARingBeamIsAsWideAsItsOuterEdges) {
  IesProfile p;
  for (double g = 0; g <= 90 + 1e-9; g += 0.25) p.vertical.push_back(g);
  p.horizontal = {0};
  for (double g : p.vertical) p.candela.push_back(100 * std::exp(-std::pow((g - 5) / 3, 2)));
  const PhotometricSummary s = photometricSummary(p);
  EXPECT_NEAR(s.c0c180.beam, 2 * (5 + 3 * std::sqrt(std::log(2.0))), 0.05);
  EXPECT_NEAR(s.c0c180.field, 2 * (5 + 3 * std::sqrt(std::log(10.0))), 0.05);
  EXPECT_NEAR(s.c0c180.beamHigh, -s.c0c180.beamLow, 1e-9);
  EXPECT_NEAR(s.c90c270.beam, s.c0c180.beam, 1e-9);
}

// A ray set's flux and zones are its rays' own sums (683 lm/W), whatever the bins: rays of 1 W at
// gamma 5 degrees, 2 W at 25 and 0.5 W at 95 (upward), spread around the axis.
TEST(PhotometricSummary, ARaySetsZonesAreItsRaysSums) {
  RaySet rays;
  rays.header.radiantFluxFlag = true;
  const double toRad = kPi / 180;
  const auto add = [&](double gamma, double watts, int n) {
    for (int k = 0; k < n; ++k) {
      const double c = 360.0 * k / n * toRad, g = gamma * toRad;
      for (const double v : {0.0, 0.0, 0.0, std::sin(g) * std::cos(c), std::sin(g) * std::sin(c),
                             std::cos(g), watts})
        rays.data.push_back(static_cast<float>(v));
    }
    rays.header.rayCount += static_cast<uint64_t>(n);
  };
  add(5, 1, 40);
  add(25, 2, 60);
  add(95, 0.5, 20);
  double bins = 0;
  const PhotometricSummary s = photometricSummaryOfRays(rays, &bins);
  EXPECT_EQ(bins, 5);  // 120 rays: no bin holds 100
  EXPECT_NEAR(s.zonalFlux[0], 683 * 40, 1e-6);
  EXPECT_NEAR(s.zonalFlux[2], 683 * 120, 1e-6);
  EXPECT_NEAR(s.zonalFlux[9], 683 * 10, 1e-6);
  EXPECT_NEAR(s.flux, 683 * 170, 1e-6);
  EXPECT_NEAR(s.downwardFraction, 100.0 * 160 / 170, 1e-9);
  // The brightest bins: the 5-degree ring's, 40 W over a ring sin 25 / sin 5 = 4.8 times smaller
  // in solid angle than the 25-degree ring's 120 W.
  EXPECT_EQ(s.maxGamma, 5);
}

// The polar diagram of a cosine distribution of 500 cd from lamps of 2000 lm: 250 cd/klm at the
// nadir in both planes, nothing above the horizon, the beam's edges marked at -60 and +60 degrees;
// without the lamps' flux, cd per 1000 lm of its own flux (pi 500 lm).
TEST(PolarDiagram, ACosineDistributionInCdPerKlm) {
  const double I0 = 500, toRad = kPi / 180;
  IesProfile p;
  for (double g = 0; g <= 90 + 1e-9; g += 0.5) p.vertical.push_back(g);
  p.horizontal = {0};
  for (double g : p.vertical) p.candela.push_back(I0 * std::cos(g * toRad));
  const PolarPlot plot = polarDiagram(p, "cosine", 2000);
  ASSERT_EQ(plot.series.size(), 2u);
  for (const PolarSeries& s : plot.series)
    for (size_t i = 0; i < s.angleDeg.size(); ++i) {
      const double t = s.angleDeg[i];
      EXPECT_NEAR(s.value[i], std::abs(t) <= 90 ? 250 * std::cos(t * toRad) : 0, 0.02) << t;
    }
  ASSERT_EQ(plot.marks.size(), 2u);
  EXPECT_NEAR(plot.marks[0].angleDeg, 60, 0.05);
  EXPECT_NEAR(plot.marks[1].angleDeg, -60, 0.05);
  EXPECT_NE(plot.note.find("light output ratio"), std::string::npos);
  const PolarPlot own = polarDiagram(p, "cosine");
  EXPECT_NEAR(own.series[0].value[own.series[0].value.size() / 2], 1000 / kPi, 0.5);
  EXPECT_EQ(own.unit, "cd/klm");
}

}  // namespace luxfield
