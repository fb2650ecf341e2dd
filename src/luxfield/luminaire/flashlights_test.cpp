// The physical luminaire models: optics primitives, forward power against the backward ground
// truth at two distances, forward splats against backward projections, and each model's
// characteristic pattern.
#include "luxfield/luminaire/flashlights.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/util/error.h"

namespace luxfield {
namespace {

double integral(const Image& img, const ProjectionSpec& p) {
  double s = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) s += img.at(x, y, 1);
  return s * (p.width / p.resX) * (p.height / p.resY);
}

ProjectionSpec catchAll(const Luminaire& lum, double z, int res) {
  const ExitRegion ex = lum.exitRegion();
  ProjectionSpec p;
  p.distance = z;
  const double reach = std::max(std::max(-ex.xMin, ex.xMax), std::max(-ex.yMin, ex.yMax)) +
                       z * std::tan(ex.maxAngle);
  p.width = p.height = 2 * reach * 1.02;
  p.resX = p.resY = res;
  return p;
}

GroundTruthResult truth(const Luminaire& lum, const ProjectionSpec& p, double target,
                        int maxSamples, GroundTruthMethod method = GroundTruthMethod::Backward) {
  GroundTruthSpec s;
  s.plane = p;
  s.method = method;
  s.targetRelativeRmse = target;
  s.maxSamplesPerPixel = maxSamples;
  s.maxPhotons = int64_t{1} << 24;
  return projectLuminaire(lum, s);
}

double integralError(const GroundTruthResult& g, const ProjectionSpec& p) {
  double var = 0;
  for (size_t i = 1; i < g.standardError.data().size(); i += 3)
    var += static_cast<double>(g.standardError.data()[i]) * g.standardError.data()[i];
  return std::sqrt(var) * (p.width / p.resX) * (p.height / p.resY);
}

}  // namespace

TEST(Optics, ReflectionRefractionFresnel) {
  const Vec3 d = normalize(Vec3(1, 0, -1));
  const Vec3 r = reflect(d, {0, 0, 1});
  EXPECT_NEAR(r.x, d.x, 1e-15);
  EXPECT_NEAR(r.z, -d.z, 1e-15);
  // Snell: sin(theta_t) = sin(theta_i) / 1.5.
  const auto t = refract(d, {0, 0, 1}, 1 / 1.5);
  ASSERT_TRUE(t);
  EXPECT_NEAR(std::hypot(t->x, t->y), std::sin(kPi / 4) / 1.5, 1e-12);
  EXPECT_LT(t->z, 0);
  EXPECT_FALSE(refract(normalize(Vec3(1, 0, -0.2)), {0, 0, 1}, 1.5));  // total internal reflection
  EXPECT_NEAR(fresnelDielectric(1, 1 / 1.5), 0.04, 1e-12);             // ((n - 1) / (n + 1))^2
  EXPECT_NEAR(fresnelDielectric(1e-9, 1 / 1.5), 1, 1e-6);              // grazing
  EXPECT_EQ(fresnelDielectric(0.1, 1.5), 1);                           // beyond the critical angle
}

class Models : public ::testing::TestWithParam<const char*> {};

TEST_P(Models, ForwardPowerEqualsTheBackwardProjectionAtTwoDistances) {
  const auto lum = makeLuminaire(GetParam());
  const Color flux = lum->totalFlux();
  ASSERT_GT(flux[1], 0);
  // The forward sampler, fresh seed, against the model's own flux.
  Rng rng(777);
  double sum = 0, sumSq = 0;
  const int n = 300000;
  for (int i = 0; i < n; ++i) {
    const auto ray = lum->sample(rng);
    if (!ray) continue;
    ASSERT_NEAR(ray->origin.z, 0, 1e-12);
    ASSERT_GT(ray->direction.z, 0);
    // Every sampled ray is one the backward trace sees with the same (non-zero) radiance.
    if (i < 2000) {
      ASSERT_GT(lum->radiance(ray->origin, ray->direction)[1], 0) << i;
    }
    sum += ray->power[1];
    sumSq += ray->power[1] * ray->power[1];
  }
  const double mean = sum / n, stderr = std::sqrt((sumSq / n - mean * mean) / n);
  EXPECT_NEAR(mean / flux[1], 1, 4 * stderr / mean + 2e-3);
  // Both ground truths integrated over planes that catch everything: the forward one to 0.5 %,
  // the backward one within its own error estimate.
  for (double z : {0.25, 1.0}) {
    const ProjectionSpec p = catchAll(*lum, z, 24);
    const GroundTruthResult fwd = truth(*lum, p, 0.01, 0, GroundTruthMethod::Forward);
    EXPECT_NEAR(integral(fwd.irradiance, p) / flux[1], 1.0, 0.005) << GetParam() << " z = " << z;
    const GroundTruthResult back = truth(*lum, p, 0.01, 16384);
    EXPECT_NEAR(integral(back.irradiance, p), flux[1], 4 * integralError(back, p) + 0.005 * flux[1])
        << GetParam() << " z = " << z;
  }
}

TEST_P(Models, ForwardAndBackwardProjectionsAgreeWithinNoise) {
  // Reciprocity: the backward radiance and the forward sampler, two independent estimators,
  // give the same image up to their estimated errors (a per-pixel z-test, Mitsuba style).
  const auto lum = makeLuminaire(GetParam());
  ProjectionSpec p = catchAll(*lum, 0.5, 16);
  p.width *= 0.5;
  p.height *= 0.5;
  const GroundTruthResult back = truth(*lum, p, 0.01, 16384);
  const GroundTruthResult fwd = truth(*lum, p, 0.01, 0, GroundTruthMethod::Forward);
  // Backward QMC on these sparse integrands has heavy tails, so its replicate error estimate is
  // unreliable in single pixels: require the bulk to agree (median |z|) and the image as a whole
  // (relative L1 difference).
  std::vector<double> zs;
  double num = 0, den = 0;
  for (size_t i = 1; i < back.irradiance.data().size(); i += 3) {
    const double b = back.irradiance.data()[i], f = fwd.irradiance.data()[i];
    num += std::abs(b - f);
    den += f;
    const double sb = back.standardError.data()[i], sf = fwd.standardError.data()[i];
    if (sb > 0 && sf > 0) zs.push_back(std::abs(b - f) / std::sqrt(sb * sb + sf * sf));
  }
  ASSERT_GT(zs.size(), 20u);
  std::nth_element(zs.begin(), zs.begin() + static_cast<long>(zs.size() / 2), zs.end());
  EXPECT_LT(zs[zs.size() / 2], 1.5) << GetParam();  // |z| of a standard normal: median 0.67
  // At these quick sample counts the backward estimate is still noisy (4 % to 14 % L1); the
  // statistical suite (flashlights_stattest.cpp) converges both and requires 3 %.
  EXPECT_LT(num / den, 0.25) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(All, Models, ::testing::Values("maglite", "led-flashlight", "bike-light"));

TEST(Maglite, DefocusedFilamentGivesADarkCentre) {
  const auto lum = makeLuminaire("maglite");
  ProjectionSpec p;
  p.distance = 0.75;
  p.width = p.height = 0.6;
  p.resX = p.resY = 31;
  const Image img = truth(*lum, p, 0.02, 4096).irradiance;
  float peak = 0;
  for (float v : img.data()) peak = std::max(peak, v);
  EXPECT_LT(img.at(15, 15, 1), 0.3f * peak);  // the dark centre
  EXPECT_THROW(makeLuminaire("maglite", {{"focus-offset", "20mm"}}), Error);
  EXPECT_THROW(makeLuminaire("maglite", {{"focus-ofset", "1mm"}}), Error);
}

TEST(LedFlashlight, ThreeFoldSymmetricNotRound) {
  const auto lum = makeLuminaire("led-flashlight");
  // Irradiance at points of a circle around the axis, at 750 mm.
  auto at = [&](double angle) {
    ProjectionSpec p;
    p.distance = 0.75;
    p.width = p.height = 0.01;
    p.resX = p.resY = 1;
    p.centre = {0.09 * std::cos(angle), 0.09 * std::sin(angle)};
    return truth(*lum, p, 0.01, 65536).irradiance.at(0, 0, 1);
  };
  const double a0 = at(kPi / 2), a120 = at(kPi / 2 + 2 * kPi / 3), opposite = at(-kPi / 2);
  EXPECT_NEAR(a120 / a0, 1, 0.05);  // a rotation by 120 degrees maps the pattern onto itself
  EXPECT_GT(a0 / opposite, 1.5);    // but it is not round: a triangle points one way
}

TEST(BikeLight, NarrowVerticalStripesThatChangeWithDistance) {
  const auto lum = makeLuminaire("bike-light");
  // A row through the upper band at 75 cm: one stripe per lenslet.
  ProjectionSpec p;
  p.distance = 0.75;
  p.width = 1.2;
  p.height = 0.01;
  p.centre = {0, 0.23};
  p.resX = 240;
  p.resY = 1;
  const Image row = truth(*lum, p, 0.01, 4096).irradiance;
  float peak = 0;
  for (float v : row.data()) peak = std::max(peak, v);
  int stripes = 0;
  bool inside = false;
  for (int x = 0; x < p.resX; ++x) {
    const bool bright = row.at(x, 0, 1) > 0.5f * peak;
    stripes += bright && !inside;
    inside = bright;
  }
  EXPECT_EQ(stripes, 10);
  // Near field: seen at the same angles, 18.7 cm and 75 cm differ strongly.
  auto angular = [&](double z) {
    ProjectionSpec q;
    q.distance = z;
    q.width = 1.2 * z / 0.75;
    q.height = 0.8 * z / 0.75;
    q.resX = 48;
    q.resY = 32;
    Image img = truth(*lum, q, 0.02, 4096).irradiance;
    double s = 0;
    for (float v : img.data()) s += v;
    for (float& v : img.data()) v = static_cast<float>(v / s);
    return img;
  };
  const Image nearImg = angular(0.187), farImg = angular(0.75);
  double diff = 0, total = 0;
  for (size_t i = 1; i < nearImg.data().size(); i += 3) {
    diff += std::abs(nearImg.data()[i] - farImg.data()[i]);
    total += farImg.data()[i];
  }
  EXPECT_GT(diff / total, 0.2);
}

}  // namespace luxfield
