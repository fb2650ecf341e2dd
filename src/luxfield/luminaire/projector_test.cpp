// The thin-lens slide projector: exact pixel lookup, the focus-plane image, and forward power
// against backward ground truth.
#include "luxfield/luminaire/projector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/util/error.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {
namespace {

// Every pixel distinct, so a wrong lookup cannot go unnoticed.
Image codedSlide(int W, int H) {
  Image img(W, H, 3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      img.at(c, r, 0) = static_cast<float>((c + W * r + 1.0) / (W * H + 1.0));
      img.at(c, r, 1) = static_cast<float>((c + 1.0) / W);
      img.at(c, r, 2) = static_cast<float>((r + 1.0) / H);
    }
  return img;
}

double integral(const Image& img, const ProjectionSpec& p, int c) {
  double s = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) s += img.at(x, y, c);
  return s * (p.width / p.resX) * (p.height / p.resY);
}

}  // namespace

TEST(SlideProjector, ThinLensGeometry) {
  const SlideProjector proj({}, builtinSlide());
  // 1/a + 1/zf = 1/f with f = 59 mm, zf = 1 m.
  EXPECT_NEAR(proj.slideDistance(), 1 / (1 / 0.059 - 1.0), 1e-15);
  EXPECT_NEAR(proj.slideHeight(), 0.024, 1e-15);  // 36 mm x 320 / 480
  EXPECT_THROW(SlideProjector({.focalLength = 0.059, .focus = 0.05}, builtinSlide()), Error);
  EXPECT_THROW(makeSlideProjector({{"focal-lenght", "50mm"}}), Error);  // unknown key
}

TEST(SlideProjector, TracedBackRaysLandOnTheRightSlidePixel) {
  const int W = 24, H = 16;
  const SlideProjector proj({.radiance = 3.0}, codedSlide(W, H));
  const double a = proj.slideDistance(), zf = 1.0;
  Rng rng(4);
  for (int i = 0; i < 2000; ++i) {
    const int c = static_cast<int>(rng.uniformInt(W)), r = static_cast<int>(rng.uniformInt(H));
    // A point inside slide pixel (c, r), its image on the focus plane, a point of the aperture.
    const double px = -0.018 + (c + 0.1 + 0.8 * rng.uniform()) * 0.036 / W;
    const double py = 0.012 - (r + 0.1 + 0.8 * rng.uniform()) * 0.024 / H;
    const Vec3 image(-(zf / a) * px, -(zf / a) * py, zf);
    const double rad = 0.025 * std::sqrt(rng.uniform()), phi = 2 * kPi * rng.uniform();
    const Vec3 q(rad * std::cos(phi), rad * std::sin(phi), 0);
    const Vec3 w = normalize(image - q);
    const Color L = proj.radiance(q + w * 0.37, w);  // any point of the line
    ASSERT_FLOAT_EQ(static_cast<float>(L[0]), static_cast<float>(3.0 * proj.slide().at(c, r, 0)))
        << c << "," << r;
    ASSERT_FLOAT_EQ(static_cast<float>(L[2]), static_cast<float>(3.0 * proj.slide().at(c, r, 2)));
  }
  // Outside the aperture: nothing.
  EXPECT_EQ(proj.radiance({0.026, 0, 0}, {0, 0, 1})[0], 0.0);
}

TEST(SlideProjector, FocusPlaneShowsTheSlideMagnifiedInvertedTimesTheApertureFalloff) {
  const int W = 12, H = 8;
  const SlideProjector proj({}, codedSlide(W, H));
  const double m = 1.0 / proj.slideDistance();  // zf / a
  GroundTruthSpec spec;
  spec.plane.distance = 1.0;
  spec.plane.width = 0.036 * m;
  spec.plane.height = 0.024 * m;
  spec.plane.resX = W;
  spec.plane.resY = H;
  spec.targetRelativeRmse = 0.001;
  spec.method = GroundTruthMethod::Backward;
  const GroundTruthResult gt = projectLuminaire(proj, spec);
  EXPECT_LE(gt.relativeRmse, 0.001);
  const QuadratureRule& g = gaussLegendre(4);
  const double pw = spec.plane.width / W, ph = spec.plane.height / H;
  for (int Y = 0; Y < H; ++Y)
    for (int X = 0; X < W; ++X) {
      // Output pixel (X, Y) shows slide pixel (W - 1 - X, H - 1 - Y): inverted both ways.
      double falloff = 0;
      for (size_t i = 0; i < 4; ++i)
        for (size_t j = 0; j < 4; ++j) {
          const double x = -spec.plane.width / 2 + pw * (X + 0.5 * (1 + g.nodes[i]));
          const double y = spec.plane.height / 2 - ph * (Y + 0.5 * (1 + g.nodes[j]));
          falloff += 0.25 * g.weights[i] * g.weights[j] *
                     pointToDiscIntegral(1.0, std::hypot(x, y), 0.025);
        }
      const double expected = proj.slide().at(W - 1 - X, H - 1 - Y, 0) * falloff;
      EXPECT_NEAR(gt.irradiance.at(X, Y, 0) / expected, 1.0, 0.005) << X << "," << Y;
    }
}

TEST(SlideProjector, ForwardPowerEqualsTheFluxAndTheProjectedIntegral) {
  const SlideProjector proj({}, builtinSlide());
  const Color flux = proj.totalFlux();
  // Forward: mean sample power.
  Rng rng(8);
  double sum = 0, sumSq = 0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) {
    const auto ray = proj.sample(rng);
    ASSERT_TRUE(ray);
    ASSERT_NEAR(ray->origin.z, 0, 1e-15);
    ASSERT_GT(ray->direction.z, 0);
    sum += ray->power[0];
    sumSq += ray->power[0] * ray->power[0];
  }
  const double mean = sum / n, stderr = std::sqrt((sumSq / n - mean * mean) / n);
  EXPECT_NEAR(mean, flux[0], 4 * stderr + 1e-12);
  EXPECT_LT(stderr / mean, 0.002);
  // Backward: the ground-truth projection integrated over a plane that catches everything.
  for (double z : {0.5, 1.5}) {
    GroundTruthSpec spec;
    spec.plane.distance = z;
    spec.plane.width = spec.plane.height =
        2 * (0.025 + z * std::tan(proj.exitRegion().maxAngle)) * 1.1;
    spec.plane.resX = spec.plane.resY = 64;
    spec.targetRelativeRmse = 0.005;
    spec.method = GroundTruthMethod::Backward;
    const GroundTruthResult gt = projectLuminaire(proj, spec);
    EXPECT_NEAR(integral(gt.irradiance, spec.plane, 0) / flux[0], 1.0, 0.005) << "z = " << z;
  }
}

TEST(SlideProjector, ForwardSplatsMatchTheBackwardProjection) {
  // Reciprocity: photons sampled forwards and binned agree with the backward ground truth.
  const SlideProjector proj({}, builtinSlide());
  ProjectionSpec plane;
  plane.distance = 0.6;
  plane.width = 0.9;
  plane.height = 0.6;
  plane.resX = 24;
  plane.resY = 16;
  GroundTruthSpec spec;
  spec.plane = plane;
  spec.targetRelativeRmse = 0.003;
  spec.method = GroundTruthMethod::Backward;
  const Image truth = projectLuminaire(proj, spec).irradiance;
  const Image splat = splatLuminaire(proj, plane, 2000000, 3);
  double num = 0, den = 0;
  for (size_t i = 0; i < truth.data().size(); i += 3) {
    num += std::abs(truth.data()[i] - splat.data()[i]);
    den += truth.data()[i];
  }
  EXPECT_LT(num / den, 0.03);
}

}  // namespace luxfield
