// The materials tested as Mitsuba 3 tests its BSDFs: for every material and several
// outgoing directions, sample() against pdf() by a chi-square test over the sphere, sample()'s
// value and pdf against eval() and pdf(), reciprocity, energy conservation (a white furnace:
// albedo <= 1, and exactly 1 where nothing is lost), and the GGX directional albedo by sampling
// against an independent deterministic integral of eval().
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "luxfield/render/material.h"
#include "luxfield/sampling/chisquare.h"
#include "luxfield/util/quadrature.h"
#include "luxfield/util/rng.h"
#include "luxfield/util/warp.h"

namespace luxfield {
namespace {

struct Case {
  std::string name;
  std::shared_ptr<Material> m;
};

std::shared_ptr<const Image> checkerTexture() {
  auto t = std::make_shared<Image>(4, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x)
      for (int c = 0; c < 3; ++c)
        t->at(x, y, c) = ((x + y) % 2 ? 0.9f : 0.2f) * (c == 0 ? 1.0f : 0.7f);
  return t;
}

// The non-delta materials (the chi-square and consistency tests need a density).
std::vector<Case> smoothCases() {
  return {{"diffuse", makeDiffuse(Color(0.7))},
          {"textured diffuse", makeDiffuse(Color(1.0), checkerTexture())},
          {"glossy a=0.5", makeGlossy(Color(0.9, 0.7, 0.4), 0.5)},
          {"glossy a=0.2", makeGlossy(Color(0.9), 0.2)},
          {"glossy a=0.08", makeGlossy(Color(1.0), 0.08)}};
}

Vec3 direction(double thetaDeg, double phiDeg) {
  const double t = thetaDeg * kPi / 180, p = phiDeg * kPi / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

const Vec2 kUv(0.37, 0.61);

TEST(Material, SamplingMatchesThePdfByChiSquare) {
  std::vector<Vec3> wos = {direction(0, 0), direction(35, 20), direction(70, 200),
                           direction(85, 300)};
  const int tests = static_cast<int>(smoothCases().size() * wos.size());
  for (const Case& c : smoothCases())
    for (const Vec3 wo : wos) {
      DirectionTest t;
      t.samples = 300000;
      // A narrow lobe needs finer bins and quadrature to be resolved.
      if (c.name == "glossy a=0.08") {
        t.cosBins = 40;
        t.quadrature = 24;
      }
      const ChiSquareResult r = chiSquareDirections(
          [&](double u1, Vec2 u2) -> std::optional<Vec3> {
            const auto s = c.m->sample(wo, kUv, u1, u2);
            if (!s) return std::nullopt;
            return s->wi;
          },
          [&](Vec3 wi) { return c.m->pdf(wo, wi, kUv); }, t);
      EXPECT_GT(r.pValue, sidakLevel(0.01, tests))
          << c.name << " wo.z " << wo.z << ": " << r.summary();
      EXPECT_EQ(r.outsideMass, 0) << c.name;
    }
}

// The test can fail: a cosine-power lobe sampled as if it were a cosine.
TEST(Material, TheChiSquareTestRejectsAWrongPdf) {
  const auto m = makeDiffuse(Color(0.5));
  const ChiSquareResult r = chiSquareDirections(
      [&](double u1, Vec2 u2) -> std::optional<Vec3> {
        return m->sample(Vec3(0, 0, 1), kUv, u1, u2)->wi;
      },
      [](Vec3 wi) { return wi.z > 0 ? 3 * wi.z * wi.z / (2 * kPi) : 0; });
  EXPECT_LT(r.pValue, 1e-6) << r.summary();
}

TEST(Material, SampledValuesAndPdfsAreThoseOfEvalAndPdf) {
  Rng rng(5);
  for (const Case& c : smoothCases())
    for (const Vec3 wo : {direction(10, 0), direction(50, 90), direction(80, 10)})
      for (int i = 0; i < 2000; ++i) {
        const auto s = c.m->sample(wo, kUv, rng.uniform(), {rng.uniform(), rng.uniform()});
        if (!s) continue;
        ASSERT_FALSE(s->delta);
        const Color f = c.m->eval(wo, s->wi, kUv);
        ASSERT_NEAR(s->f.r, f.r, 1e-9 * std::max(1.0, f.r)) << c.name;
        ASSERT_NEAR(s->f.b, f.b, 1e-9 * std::max(1.0, f.b)) << c.name;
        ASSERT_NEAR(s->pdf, c.m->pdf(wo, s->wi, kUv), 1e-9 * std::max(1.0, s->pdf)) << c.name;
        ASSERT_NEAR(length(s->wi), 1, 1e-12) << c.name;
      }
}

TEST(Material, ReflectionIsReciprocal) {
  Rng rng(6);
  for (const Case& c : smoothCases())
    for (int i = 0; i < 5000; ++i) {
      const Vec3 a = sampleCosineHemisphere({rng.uniform(), rng.uniform()}),
                 b = sampleCosineHemisphere({rng.uniform(), rng.uniform()});
      const Color fab = c.m->eval(a, b, kUv), fba = c.m->eval(b, a, kUv);
      ASSERT_NEAR(fab.r, fba.r, 1e-9 * std::max(1.0, fab.r)) << c.name;
      ASSERT_NEAR(fab.g, fba.g, 1e-9 * std::max(1.0, fab.g)) << c.name;
    }
}

// The directional albedo integral f cos over the hemisphere, by sampling (mean of f cos / pdf;
// for delta lobes f |cos| / pdf is the lobe's weight), with photonScale so a dielectric's
// radiance scaling is undone: the flux it keeps.
Color sampledAlbedo(const Material& m, Vec3 wo, int n, uint64_t seed, bool flux) {
  Rng rng(seed);
  Color sum;
  for (int i = 0; i < n; ++i) {
    const auto s = m.sample(wo, kUv, rng.uniform(), {rng.uniform(), rng.uniform()});
    if (!s || !(s->pdf > 0)) continue;
    sum += s->f * (std::abs(s->wi.z) / s->pdf * (flux ? m.photonScale(wo, s->wi) : 1.0));
  }
  return sum / n;
}

TEST(Material, WhiteFurnace) {
  // Lossless materials keep exactly all the energy; every sample's weight is 1.
  const auto white = makeDiffuse(Color(1)), mirror = makeMirror(Color(1)),
             glass = makeDielectric(1.5);
  for (const Vec3 wo : {direction(0, 0), direction(45, 30), direction(89, 100)}) {
    EXPECT_NEAR(sampledAlbedo(*white, wo, 1000, 1, false).g, 1, 1e-12);
    EXPECT_NEAR(sampledAlbedo(*mirror, wo, 1000, 2, false).g, 1, 1e-12);
    // Glass from outside and from inside (where total internal reflection sets in past 41.8 deg).
    EXPECT_NEAR(sampledAlbedo(*glass, wo, 1000, 3, true).g, 1, 1e-12);
    EXPECT_NEAR(sampledAlbedo(*glass, Vec3(wo.x, wo.y, -wo.z), 1000, 4, true).g, 1, 1e-12);
  }
  // Everything else keeps at most what arrives.
  for (const Case& c : smoothCases())
    for (const Vec3 wo : {direction(0, 0), direction(60, 0), direction(85, 0)}) {
      const Color a = sampledAlbedo(*c.m, wo, 200000, 7, false);
      EXPECT_LE(a.max(), 1.0 + 0.01) << c.name << " wo.z " << wo.z;
    }
  // A smooth perfect conductor (F = 1) at normal incidence loses nothing: the GGX albedo tends
  // to 1.
  EXPECT_NEAR(sampledAlbedo(*makeGlossy(Color(1), 0.01), direction(0, 0), 100000, 8, false).g, 1,
              0.005);
}

// The GGX directional albedo, by sampling and by a deterministic integral of eval() over the
// half-vector hemisphere (Gauss-Legendre in tan^2 theta_h mapped to [0, 1) and in phi):
// int f cos d wi = int f(wo, wi(h)) wi.z 4 |wo . h| d omega_h.
TEST(Material, GgxAlbedoAgreesWithAnIndependentIntegral) {
  const QuadratureRule& rule = gaussLegendre(64);
  for (const double alpha : {0.1, 0.3, 0.7, 1.0})
    for (const double theta : {0.0, 40.0, 75.0}) {
      const auto m = makeGlossy(Color(1), alpha);
      const Vec3 wo = direction(theta, 0);
      double integral = 0;
      for (size_t i = 0; i < rule.nodes.size(); ++i) {
        const double u =
            0.5 * (rule.nodes[i] + 1);  // tan^2 = a^2 u / (1 - u): d(tan^2) = a^2 / (1 - u)^2 du
        const double t2 = alpha * alpha * u / (1 - u), c = 1 / std::sqrt(1 + t2);
        // d omega_h = sin theta d theta d phi = d(cos theta) d phi; d cos / d tan^2 = -c^3 / 2.
        const double jac = 0.5 * c * c * c * alpha * alpha / ((1 - u) * (1 - u)) * 0.5;
        for (size_t j = 0; j < rule.nodes.size(); ++j) {
          const double phi = kPi * (rule.nodes[j] + 1);
          const double s = std::sqrt(std::max(0.0, 1 - c * c));
          const Vec3 h(s * std::cos(phi), s * std::sin(phi), c);
          const double oh = dot(wo, h);
          if (oh <= 0) continue;
          const Vec3 wi = h * (2 * oh) - wo;
          if (wi.z <= 0) continue;
          integral += rule.weights[i] * rule.weights[j] * kPi * jac * m->eval(wo, wi, kUv).g *
                      wi.z * 4 * oh;
        }
      }
      const double sampled = sampledAlbedo(*m, wo, 400000, 9, false).g;
      std::printf("[ ggx ] alpha %.1f theta %2.0f deg: albedo %.4f (integral), %.4f (sampled)\n",
                  alpha, theta, integral, sampled);
      EXPECT_NEAR(sampled, integral, 0.01 * integral) << "alpha " << alpha << " theta " << theta;
      EXPECT_LE(integral, 1.0 + 1e-6);
      // Rougher surfaces lose more to the single-scattering model's missing interreflections.
      if (theta == 0 && alpha == 1.0) {
        EXPECT_LT(integral, 0.9);
      }
    }
}

}  // namespace
}  // namespace luxfield
