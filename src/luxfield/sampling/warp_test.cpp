// The warps of util/warp.h as Mitsuba tests its own: each sample against its pdf by chi-square,
// each inverse as a round trip, each pdf integrating to one over its domain.
#include "luxfield/util/warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "luxfield/sampling/chisquare.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

struct DirectionWarp {
  const char* name;
  std::function<Vec3(Vec2)> sample;
  std::function<double(Vec3)> pdf;
  std::function<Vec2(Vec3)> invert;
};

std::vector<DirectionWarp> directionWarps() {
  // The cones end on a bin edge of the chi-square's 20 steps of cos theta (0.8 and 0.7): its
  // midpoint quadrature cannot integrate a density that jumps inside a bin.
  const double cosMax = 0.8, sin2 = 1 - 0.7 * 0.7;
  return {
      {"uniform sphere", sampleUniformSphere, [](Vec3) { return uniformSpherePdf(); },
       invertUniformSphere},
      {"uniform cone", [=](Vec2 u) { return sampleUniformCone(u, cosMax); },
       [=](Vec3 w) { return uniformConePdf(w, cosMax); },
       [=](Vec3 w) { return invertUniformCone(w, cosMax); }},
      {"cosine hemisphere", sampleCosineHemisphere, cosineHemispherePdf, invertCosineHemisphere},
      {"cosine cone", [=](Vec2 u) { return sampleCosineCone(u, sin2); },
       [=](Vec3 w) { return cosineConePdf(w, sin2); },
       [=](Vec3 w) { return invertCosineCone(w, sin2); }},
  };
}

TEST(Warp, EveryDirectionWarpPassesChiSquareAgainstItsPdf) {
  for (const DirectionWarp& w : directionWarps()) {
    const ChiSquareResult r = chiSquareDirections(
        [&](double, Vec2 u) -> std::optional<Vec3> { return w.sample(u); }, w.pdf);
    EXPECT_GT(r.pValue, 0.001) << w.name << ": " << r.summary();
  }
}

TEST(Warp, TheChiSquareCatchesAWarpWithTheWrongPdf) {
  // The uniform cone's samples against the cosine-weighted cone's density of the same angle.
  const double cosMax = 0.8, sin2 = 1 - cosMax * cosMax;
  const ChiSquareResult r = chiSquareDirections(
      [&](double, Vec2 u) -> std::optional<Vec3> { return sampleUniformCone(u, cosMax); },
      [&](Vec3 w) { return cosineConePdf(w, sin2); });
  EXPECT_LT(r.pValue, 1e-6) << r.summary();
}

TEST(Warp, EveryInverseIsARoundTrip) {
  Rng rng(3);
  for (const DirectionWarp& w : directionWarps())
    for (int i = 0; i < 20000; ++i) {
      const Vec2 u(rng.uniform(), rng.uniform());
      const Vec3 d = w.sample(u);
      ASSERT_NEAR(length(d), 1, 1e-12) << w.name;
      ASSERT_GT(w.pdf(d), 0) << w.name;
      const Vec2 back = w.invert(d);
      ASSERT_NEAR(back.x, u.x, 1e-7) << w.name;
      ASSERT_NEAR(back.y, u.y, 1e-9) << w.name;
    }
  for (int i = 0; i < 20000; ++i) {
    const Vec2 u(rng.uniform(), rng.uniform());
    const Vec2 p = sampleUniformDisk(u), back = invertUniformDisk(p);
    ASSERT_LE(p.x * p.x + p.y * p.y, 1 + 1e-12);
    ASSERT_NEAR(back.x, u.x, 1e-9);
    ASSERT_NEAR(back.y, u.y, 1e-9);
  }
}

TEST(Warp, TheDiskIsUniformInArea) {
  // The share inside radius r is r^2, and each quadrant holds a quarter.
  Rng rng(4);
  constexpr int kN = 200000;
  int inside = 0, quadrant = 0;
  for (int i = 0; i < kN; ++i) {
    const Vec2 p = sampleUniformDisk({rng.uniform(), rng.uniform()});
    inside += p.x * p.x + p.y * p.y < 0.25;
    quadrant += p.x > 0 && p.y > 0;
  }
  const double sigma = std::sqrt(0.25 * 0.75 / kN);
  EXPECT_NEAR(inside / double(kN), 0.25, 5 * sigma);
  EXPECT_NEAR(quadrant / double(kN), 0.25, 5 * sigma);
  EXPECT_NEAR(uniformDiskPdf() * kPi, 1, 1e-15);
}

TEST(Warp, ConePdfsAreZeroOutsideTheCone) {
  const double cosMax = std::cos(0.3);
  EXPECT_EQ(uniformConePdf(normalize(Vec3(1, 0, 1)), cosMax), 0);
  EXPECT_EQ(cosineConePdf(normalize(Vec3(1, 0, 1)), 1 - cosMax * cosMax), 0);
  EXPECT_EQ(cosineHemispherePdf(Vec3(0, 0, -1)), 0);
}

}  // namespace
}  // namespace luxfield
