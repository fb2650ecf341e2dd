// Projections: flux conservation against Eq. 10, the inverse-square limit, agreement of the
// exact separable integration with brute-force quadrature, orientation and output files.
#include "luxfield/lightfield/projection.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/image/io.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

// Setup A-like: 7x7 views 1 mm apart, 30 x 30 windows of 0.25 mm moving 4 pixels per view.
LightField beamLightField(double tiltX = 0, double tiltY = 0) {
  LightFieldGeometry g;
  g.zS = 0.02;
  g.d = 0.035;
  g.Nu = g.Nv = 7;
  g.du = g.dv = 1e-3;
  g.W = g.H = 30;
  g.ds = g.dt = 0.25e-3;
  g.sw = g.sh = 4;
  return makeSpanLightField(g, {}, beamCoefficients(2.5e-3, 0.08, g.d, tiltX, tiltY));
}

// Half-width of the region on the plane z that every ray of the light field can reach.
double footprint(const LightFieldGeometry& g, double z) {
  const double uMax = std::abs(g.uView(0)) + g.du;
  const double sMax = std::abs(g.s0());
  const double D = z - g.zS;
  return std::abs(uMax + (sMax + uMax) * std::abs(D) / g.d) * 1.05 + 1e-3;
}

double integrate(const Image& img, double pixelArea, int c = 0) {
  double sum = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) sum += img.at(x, y, c);
  return sum * pixelArea;
}

}  // namespace

TEST(Projection, ConservesTheTotalFluxAtEveryDistance) {
  const LightField lf = beamLightField(0.05, -0.03);
  const double flux = lf.totalFlux()[0];
  ASSERT_GT(flux, 0);
  for (double z : {0.0, 0.01, 0.03, 0.055, 0.2, 0.75, 3.0}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = p.height = 2 * footprint(lf.geometry(), z);
    p.resX = p.resY = 96;
    const Image img = project(lf, p);
    const double area = (p.width / p.resX) * (p.height / p.resY);
    EXPECT_NEAR(integrate(img, area) / flux, 1.0, 1e-6) << "z = " << z;  // required: 0.5%
  }
}

TEST(Projection, InverseSquareLimit) {
  const LightField lf = beamLightField();
  std::vector<double> intensity;
  for (double z : {2.0, 4.0, 8.0, 16.0, 32.0}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = p.height = 1e-3 * z;  // a small patch on the axis
    p.resX = p.resY = 1;
    intensity.push_back(project(lf, p).at(0, 0) * z * z);
  }
  // E z^2 converges like 1/z: each doubling halves the change.
  for (size_t i = 2; i < intensity.size(); ++i) {
    const double prev = std::abs(intensity[i - 1] - intensity[i - 2]);
    const double cur = std::abs(intensity[i] - intensity[i - 1]);
    EXPECT_NEAR(cur / prev, 0.5, 0.1) << i;
  }
  EXPECT_LT(std::abs(intensity[4] - intensity[3]) / intensity[4], 5e-3);
}

TEST(Projection, OnTheMeasurementPlaneItIsTheSumOfTheViews) {
  // On M (D = d) every ray through a point of M carries that point's pixel of every view, and
  // the basis integrates to one step: a projection whose pixels are M's pixels must equal the
  // sum of the views' images on the global grid, pixel for pixel.
  const LightField lf = beamLightField(0.03, -0.02);
  const LightFieldGeometry& g = lf.geometry();
  ProjectionSpec p;
  p.distance = g.zS + g.d;
  p.resX = g.globalWidth();
  p.resY = g.globalHeight();
  p.width = p.resX * g.ds;
  p.height = p.resY * g.dt;
  const Image img = project(lf, p);
  double worst = 0, peak = 0;
  for (int J = 0; J < g.globalHeight(); ++J)
    for (int K = 0; K < g.globalWidth(); ++K) {
      double sum = 0;
      for (int n = 0; n < g.Nv; ++n)
        for (int m = 0; m < g.Nu; ++m) {
          const int k = K - g.offsetS(m), j = J - g.offsetT(n);
          if (k >= 0 && k < g.W && j >= 0 && j < g.H) sum += lf.E(m, n, k, j).r;
        }
      const double got = img.at(K, g.globalHeight() - 1 - J);  // row 0 is the top
      worst = std::max(worst, std::abs(got - sum));
      peak = std::max(peak, sum);
    }
  EXPECT_LT(worst, 1e-5 * peak);
}

double meanRelativeDifference(const Image& a, const Image& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.data().size(); i += 3) {
    num += std::abs(a.data()[i] - b.data()[i]);
    den += a.data()[i];
  }
  return num / den;
}

TEST(Projection, ExactIntegrationAgreesWithQuadrature) {
  // The separable closed form against brute-force quadrature of the same radiance (Eq. 8),
  // and the approximate method (Eq. 16, by quadrature) close to both. (Near S the preimages of
  // M pixels are far narrower than the quadrature cells and quadrature converges slowly: the
  // closed form is the reference there.)
  const LightField lf = beamLightField(0.04, 0.02);
  ProjectionSpec p;
  p.distance = 0.3;
  p.width = p.height = 0.05;
  p.resX = p.resY = 8;
  const Image exact = project(lf, p);
  ProjectionSpec q = p;
  q.forceQuadrature = true;
  q.quadrature = 6;
  q.supersample = 4;
  const Image quadrature = project(lf, q);
  q.method = Reconstruction::Approximate;
  const Image approx = project(lf, q);
  EXPECT_LT(meanRelativeDifference(exact, quadrature), 1e-3);
  EXPECT_LT(meanRelativeDifference(exact, approx), 1e-2);
  EXPECT_GT(meanRelativeDifference(quadrature, approx), 1e-5);
}

TEST(Projection, ImageOrientationColumnsAlongXRowsAlongMinusY) {
  // A beam tilted towards +x and +y lands right of and above the centre: top-right quadrant.
  const LightField lf = beamLightField(0.06, 0.06);
  ProjectionSpec p;
  p.distance = 0.75;
  p.width = p.height = 0.2;
  p.resX = p.resY = 32;
  const Image img = project(lf, p);
  int bx = 0, by = 0;
  float best = -1;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (img.at(x, y) > best) best = img.at(x, y), bx = x, by = y;
  EXPECT_GT(bx, 16);
  EXPECT_LT(by, 16);
  // 0.73 m beyond S along 0.06 rad: 0.044 m off the axis, i.e. pixel 16 + 0.044 / 0.2 * 32 = 23.
  EXPECT_NEAR(bx, 23, 2);
  EXPECT_NEAR(by, 31 - 23, 2);
}

TEST(Projection, RejectsImpossibleRequests) {
  const LightField lf = beamLightField();
  ProjectionSpec p;
  p.distance = lf.geometry().zS;  // S itself
  EXPECT_THROW(project(lf, p), Error);
  p.distance = -1;
  EXPECT_THROW(project(lf, p), Error);
  p.distance = 1;
  p.resX = 0;
  EXPECT_THROW(project(lf, p), Error);
}

TEST(Projection, WritesLinearAndToneMappedFiles) {
  const LightField lf = beamLightField();
  ProjectionSpec p;
  p.resX = 40;
  p.resY = 30;
  p.width = 0.4;
  p.height = 0.3;
  const Image img = project(lf, p);
  const fs::path dir = fs::temp_directory_path() / ("luxfield_proj_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  writeProjection(dir / "p.exr", img);
  writeProjection(dir / "p.pfm", img);
  writeProjection(dir / "p.png", img);
  EXPECT_EQ(readExr(dir / "p.exr").data(), img.data());
  EXPECT_EQ(readPfm(dir / "p.pfm").data(), img.data());
  const Image png = readPng(dir / "p.png");
  EXPECT_EQ(png.width(), 40);
  EXPECT_EQ(png.height(), 30);
  EXPECT_THROW(writeProjection(dir / "p.tif", img), Error);
  fs::remove_all(dir);
}

// The mosaic puts view (m, n) at column m and row Nv - 1 - n, window row j at H - 1 - j inside it,
// gap pixels of black between, negative values at 0.
TEST(ViewMosaic, PlacesEveryViewAndPixelAsDocumented) {
  const LightField lf = beamLightField();
  const LightFieldGeometry& g = lf.geometry();
  const int gap = 3;
  const Image m = viewMosaic(lf, gap);
  ASSERT_EQ(m.width(), g.Nu * (g.W + gap) - gap);
  ASSERT_EQ(m.height(), g.Nv * (g.H + gap) - gap);
  for (int n : {0, g.Nv - 1})
    for (int mm : {0, g.Nu / 2})
      for (int j : {0, g.H / 2})
        for (int k : {0, g.W - 1}) {
          const float* p =
              m.pixel(mm * (g.W + gap) + k, (g.Nv - 1 - n) * (g.H + gap) + (g.H - 1 - j));
          EXPECT_FLOAT_EQ(p[0], static_cast<float>(std::max(0.0, lf.E(mm, n, k, j).r)));
        }
  EXPECT_EQ(m.at(g.W, 0, 0), 0.0f);  // the gap
}

}  // namespace luxfield
