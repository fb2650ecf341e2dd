// The light field model: geometry checks, signed RGBE, exact reconstruction of a light field in
// the span of the basis, the approximate method's error against Appendix A's trend, Eq. 10.
#include "luxfield/lightfield/lightfield.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {

// A small Setup-A-like geometry: 5x5 views 1 mm apart, windows of 24 x 20 pixels of 0.25 mm
// that move 4 pixels per view.
LightFieldGeometry smallGeometry() {
  LightFieldGeometry g;
  g.zS = 0.02;
  g.d = 0.035;
  g.Nu = g.Nv = 5;
  g.du = g.dv = 1e-3;
  g.W = 24;
  g.H = 20;
  g.ds = g.dt = 0.25e-3;
  g.sw = g.sh = 4;
  return g;
}

// l_ij(s, t): smooth, signed, different per channel, varying over views.
Color testCoefficients(double u, double v, double s, double t) {
  const double a = 1 + 0.6 * std::sin(900 * s + 300 * u) * std::cos(700 * t - 200 * v);
  return {static_cast<float>(a), static_cast<float>(0.5 * a - 0.2), static_cast<float>(2 - a)};
}

TEST(Geometry, WindowShiftMustBeAnIntegerNumberOfPixels) {
  // The paper: grid step 5.068 mm / 4 = 1.267 mm over 27.15 mm / 150 pixels = exactly 7.
  EXPECT_EQ(movingWindowShift(5.068e-3 / 4, 27.15e-3 / 150, "s"), 7);
  try {
    movingWindowShift(1.267e-3, 0.2e-3, "s");
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("not an integer"), std::string::npos) << msg;
    EXPECT_NE(msg.find("211.2 um (6 px)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("181 um (7 px)"), std::string::npos) << msg;
  }
  LightFieldGeometry g = smallGeometry();
  g.validate();
  g.d = std::nan("");
  EXPECT_THROW(g.validate(), Error);
  g = smallGeometry();
  g.Nu = 0;
  EXPECT_THROW(g.validate(), Error);
  g = smallGeometry();
  g.ds = -1;
  EXPECT_THROW(g.validate(), Error);
  // Finite is not enough for a centre (1e308 reached Embree).
  g = smallGeometry();
  g.centre.x = 1e308;
  EXPECT_THROW(g.validate(), Error);
  g = smallGeometry();
  g.mCentre.y = -2e6;
  EXPECT_THROW(g.validate(), Error);
}

TEST(Geometry, WindowsSitOnOneGlobalGridCentredOnTheirFilters) {
  const LightFieldGeometry g = smallGeometry();
  EXPECT_EQ(g.globalWidth(), 24 + 4 * 4);
  for (int m = 0; m < g.Nu; ++m) {
    const double windowCentre = g.s0() + (g.offsetS(m) + 0.5 * g.W) * g.ds;
    EXPECT_NEAR(windowCentre, g.uView(m), 1e-15);  // the window moves with the filter
  }
  LightFieldGeometry fixed = g;
  fixed.sw = fixed.sh = 0;
  EXPECT_EQ(fixed.offsetS(3), 0);
  LightFieldGeometry reversed = g;
  reversed.sw = -4;
  EXPECT_EQ(reversed.offsetS(0), 16);
  EXPECT_EQ(reversed.offsetS(4), 0);
}

TEST(SignedRgbe, RelativeErrorWithinHalfAMantissaStep) {
  Rng rng(3);
  const int bias = signedRgbeBias(1e3);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double mag = std::pow(10.0, -5 + 8 * rng.uniform());  // within 2^27 of the bias's top
    Color v{static_cast<float>(mag * (2 * rng.uniform() - 1)),
            static_cast<float>(mag * (2 * rng.uniform() - 1)),
            static_cast<float>(mag * (2 * rng.uniform() - 1))};
    const Color back = decodeSignedRgbe(encodeSignedRgbe(v, bias), bias);
    const double maxAbs = std::max({std::abs(v.r), std::abs(v.g), std::abs(v.b)});
    if (maxAbs < std::ldexp(1.0, bias)) {  // below the range: flushed to black
      ASSERT_EQ(back.r, 0.0f);
      continue;
    }
    for (auto [a, b] : {std::pair{v.r, back.r}, std::pair{v.g, back.g}, std::pair{v.b, back.b}}) {
      worst = std::max(worst, std::abs(a - b) / maxAbs);
      ASSERT_TRUE(a * b >= 0) << "sign lost";
    }
  }
  EXPECT_LE(worst,
            1 / 255.5);  // half a step of 2^(e-8), e one higher when the largest rounds to 256
  EXPECT_GT(worst, std::ldexp(1.0, -10));  // the bound is not vacuous
  EXPECT_EQ(encodeSignedRgbe({0, 0, 0}, bias), 0u);
  const Color neg = decodeSignedRgbe(encodeSignedRgbe({-1, 0.5f, -0.25f}, bias), bias);
  EXPECT_EQ(neg.r, -1.0f);
  EXPECT_EQ(neg.g, 0.5f);
  EXPECT_EQ(neg.b, -0.25f);
  // 2^31 below the maximum: flushed to zero.
  const Color tiny = decodeSignedRgbe(encodeSignedRgbe({1e3f * 0x1p-32f, 0, 0}, bias), bias);
  EXPECT_EQ(tiny.r, 0.0f);
}

// Eq. 6 evaluated by brute force over every view: the truth the reconstruction must return.
Color spanTruth(const LightFieldGeometry& g, const Basis1D& phi, const TwoPlaneRay& r) {
  Color L{0, 0, 0};
  const int K = static_cast<int>(std::floor((r.s - g.s0()) / g.ds)),
            J = static_cast<int>(std::floor((r.t - g.t0()) / g.dt));
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m) {
      const int k = K - g.offsetS(m), j = J - g.offsetT(n);
      if (k < 0 || k >= g.W || j < 0 || j >= g.H) continue;
      const double w = phi((r.u - g.uView(m)) / g.du) * phi((r.v - g.vView(n)) / g.dv);
      const Color c = testCoefficients(g.uView(m), g.vView(n), g.s0() + (K + 0.5) * g.ds,
                                       g.t0() + (J + 0.5) * g.dt);
      L[0] += w * c.r;
      L[1] += w * c.g;
      L[2] += w * c.b;
    }
  const double R2 = (r.s - r.u) * (r.s - r.u) + (r.t - r.v) * (r.t - r.v) + g.d * g.d;
  L *= R2 * R2 / (g.d * g.d);
  return L;
}

TEST(Reconstruction, ExactMethodReproducesALightFieldInTheBasisSpan) {
  for (const std::string basis : {"bellq", "hat", "box"}) {
    const LightFieldGeometry g = smallGeometry();
    LightFieldInfo info;
    info.basis = basis;
    info.dualSpec = makeBasis(basis).defaultDualSpec();
    const LightField lf = makeSpanLightField(g, info, testCoefficients);
    const Basis1D phi = makeBasis(basis);
    Rng rng(17);
    double worst = 0, peak = 0;
    int nonzero = 0;
    for (int i = 0; i < 4000; ++i) {
      const TwoPlaneRay r{g.uView(0) - g.du + (g.Nu + 1) * g.du * rng.uniform(),
                          g.vView(0) - g.dv + (g.Nv + 1) * g.dv * rng.uniform(),
                          g.s0() + g.globalWidth() * g.ds * rng.uniform(),
                          g.t0() + g.globalHeight() * g.dt * rng.uniform()};
      const auto L = lf.radianceUnclamped(r, Reconstruction::Exact);
      const auto T = spanTruth(g, phi, r);
      for (int c = 0; c < 3; ++c) {
        worst = std::max(worst, std::abs(L[c] - T[c]));
        peak = std::max(peak, std::abs(T[c]));
        nonzero += T[c] != 0;
      }
      // Clamping happens after reconstruction only.
      const auto Lc = lf.radiance(r);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(Lc[c], std::max(L[c], 0.0));
    }
    EXPECT_GT(nonzero, 2000) << basis;
    EXPECT_LE(worst, 3e-7 * peak) << basis;  // float32 storage: machine precision
  }
}

TEST(Reconstruction, MeasurementThroughAPrintedFilterInMetres) {
  // Units end to end, without makeSpanLightField: L = R^4 / d^2 f(u) g(v) c(s, t) with f, g in
  // the primal span (metres), measured by Eq. 5 through the printed transmittance
  // phiDual((u - u_m) / du) phiDual((v - v_n) / dv), integrated numerically in metres. The
  // geometric terms cancel (cos^2 / R^2 * R^4 / d^2 = 1), so E_mn = c * int phiDual_m f du *
  // int phiDual_n g dv. A missing du, dv or grid-unit factor anywhere breaks the comparison.
  LightFieldGeometry g = smallGeometry();
  g.du = 1.5e-3;
  g.dv = 0.8e-3;  // anisotropic, so du and dv cannot be confused
  g.ds = 0.3e-3;
  g.dt = 0.2e-3;
  g.sw = 5;
  g.sh = 4;
  const BasisPair pair = makeBasisPair("bellq");
  Rng rng(23);
  std::vector<double> a(static_cast<size_t>(g.Nu)), b(static_cast<size_t>(g.Nv));
  for (double& x : a) x = 0.5 + rng.uniform();
  for (double& x : b) x = 0.5 + rng.uniform();
  auto f = [&](double u) {
    double sum = 0;
    for (int i = 0; i < g.Nu; ++i)
      sum += a[static_cast<size_t>(i)] * pair.primal((u - g.uView(i)) / g.du);
    return sum;
  };
  auto gv = [&](double v) {
    double sum = 0;
    for (int j = 0; j < g.Nv; ++j)
      sum += b[static_cast<size_t>(j)] * pair.primal((v - g.vView(j)) / g.dv);
    return sum;
  };
  auto c = [&](int K, int J) { return 1.0 + 0.01 * K + 0.02 * J; };  // per global M pixel
  // Midpoint rule in metres over each filter's support (4 grid steps), 4000 points.
  auto measure = [&](auto&& fn, double centre, double step) {
    const int N = 4000;
    double sum = 0;
    for (int i = 0; i < N; ++i) {
      const double x = centre - 2 * step + (i + 0.5) * 4 * step / N;
      sum += pair.dual.phiDual((x - centre) / step) * fn(x);
    }
    return sum * 4 * step / N;
  };
  std::vector<float> views(g.viewCount() * g.pixelsPerView() * 3);
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m) {
      const double Ef = measure(f, g.uView(m), g.du), Eg = measure(gv, g.vView(n), g.dv);
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) {
          const size_t i = ((static_cast<size_t>(n * g.Nu + m) * static_cast<size_t>(g.H) +
                             static_cast<size_t>(j)) *
                                static_cast<size_t>(g.W) +
                            static_cast<size_t>(k)) *
                           3;
          views[i] = views[i + 1] = views[i + 2] =
              static_cast<float>(c(k + g.offsetS(m), j + g.offsetT(n)) * Ef * Eg);
        }
    }
  const LightField lf(g, {}, views);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    // Rays from the central S region into the region of M every overlapping window covers.
    const TwoPlaneRay r{g.uView(1) + 2 * g.du * rng.uniform(),
                        g.vView(1) + 2 * g.dv * rng.uniform(),
                        g.uView(2) + 0.5 * g.du * (rng.uniform() - 0.5),
                        g.vView(2) + 0.5 * g.dv * (rng.uniform() - 0.5)};
    const int K = static_cast<int>(std::floor((r.s - g.s0()) / g.ds)),
              J = static_cast<int>(std::floor((r.t - g.t0()) / g.dt));
    const double R2 = (r.s - r.u) * (r.s - r.u) + (r.t - r.v) * (r.t - r.v) + g.d * g.d;
    const double truth = R2 * R2 / (g.d * g.d) * f(r.u) * gv(r.v) * c(K, J);
    worst = std::max(worst, std::abs(lf.radiance(r)[0] / truth - 1));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Reconstruction, LuminaireFrameRaysMeetTheTwoPlanes) {
  const LightFieldGeometry g = smallGeometry();
  const LightField lf = makeSpanLightField(g, {}, testCoefficients);
  const Vec3 o(0.3e-3, -0.2e-3, 0.0), w = normalize(Vec3(0.01, 0.02, 1));
  const TwoPlaneRay r = toTwoPlane(g, o, w);
  EXPECT_NEAR(r.u, o.x + w.x / w.z * g.zS, 1e-15);
  EXPECT_NEAR(r.s, o.x + w.x / w.z * (g.zS + g.d), 1e-15);
  EXPECT_EQ(lf.radiance(o, w), lf.radiance(r));
  EXPECT_EQ(lf.radiance(o, Vec3(0, 0, -1)), (Color{0, 0, 0}));
}

// Mean relative difference of the approximate (Eq. 16) from the exact (Eq. 8) reconstruction
// for a beam measured with dual filter width / d = ratio. The rays go through M pixel centres,
// where the two methods' geometric terms agree, so what remains is Eq. 13's assumption: a
// geometric term constant over the filter's support.
double approximationError(double ratio) {
  LightFieldGeometry g;
  g.du = g.dv = 1e-3;  // dual filter 4 mm
  g.d = 4e-3 / ratio;
  g.zS = 0.02;
  g.Nu = g.Nv = 7;
  g.ds = g.dt = g.d / 100;  // the same angular resolution at every d
  g.W = g.H = 100;          // +-0.5 rad
  g.sw = g.sh = 0;
  const LightField lf = makeSpanLightField(g, {}, beamCoefficients(3e-3, 0.25, g.d));
  Rng rng(5);
  double sum = 0;
  int count = 0;
  for (int i = 0; i < 20000; ++i) {
    const double u = 5e-3 * (rng.uniform() - 0.5), v = 5e-3 * (rng.uniform() - 0.5);
    const int K = static_cast<int>(g.W * rng.uniform()), J = static_cast<int>(g.H * rng.uniform());
    const TwoPlaneRay r{u, v, g.s0() + (K + 0.5) * g.ds, g.t0() + (J + 0.5) * g.dt};
    const double exact = lf.radianceUnclamped(r, Reconstruction::Exact)[0];
    if (exact < 0.1) continue;
    sum += std::abs(lf.radianceUnclamped(r, Reconstruction::Approximate)[0] - exact) / exact;
    ++count;
  }
  EXPECT_GT(count, 1000);
  return sum / count;
}

TEST(Reconstruction, ApproximateMethodFollowsAppendixA) {
  // Heidrich & Goesele 2001 bound the error: below 10% when the filter is 10% of d, about 1%
  // at 2%. Measured here (mean over a +-0.5 rad beam): 0.64%, 0.32%, 0.16%, 0.06% at 0.2, 0.1,
  // 0.05, 0.02: inside the bound and linear in filter / d.
  const double e20 = approximationError(0.2), e10 = approximationError(0.1),
               e5 = approximationError(0.05), e2 = approximationError(0.02);
  RecordProperty("error_at_0.2", std::to_string(e20));
  RecordProperty("error_at_0.1", std::to_string(e10));
  RecordProperty("error_at_0.02", std::to_string(e2));
  std::printf(
      "approximate vs exact, mean relative difference: filter/d 0.2: %.4f  0.1: %.4f  "
      "0.05: %.4f  0.02: %.4f\n",
      e20, e10, e5, e2);
  EXPECT_GT(e20, e10);
  EXPECT_GT(e10, e5);
  EXPECT_GT(e5, e2);
  EXPECT_LT(e10, 0.10);
  EXPECT_LT(e2, 0.01);
  EXPECT_GT(e10, 0.0005);       // the approximation is not accidentally exact
  EXPECT_NEAR(e10 / e2, 5, 2);  // linear in the ratio
  EXPECT_NEAR(e20 / e10, 2, 0.5);
}

TEST(Reconstruction, TotalFluxInClosedForm) {
  const LightFieldGeometry g = smallGeometry();
  const LightField lf = makeSpanLightField(g, {}, testCoefficients);
  double sum = 0;
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m)
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) sum += lf.E(m, n, k, j).r;
  EXPECT_NEAR(lf.totalFlux()[0], sum * g.ds * g.dt, 1e-12 * std::abs(sum * g.ds * g.dt));
}

TEST(Storage, RgbeUsesAQuarterOfTheMemoryWithinItsError) {
  const LightFieldGeometry g = smallGeometry();
  const LightField f = makeSpanLightField(g, {}, testCoefficients, StorageKind::Float32);
  const LightField r = makeSpanLightField(g, {}, testCoefficients, StorageKind::SignedRgbe);
  EXPECT_EQ(f.memoryBytes(), g.viewCount() * g.pixelsPerView() * 12);
  EXPECT_EQ(r.memoryBytes(), g.viewCount() * g.pixelsPerView() * 4);
  for (int k = 0; k < g.W; ++k) {
    const Color a = f.E(2, 3, k, 7), b = r.E(2, 3, k, 7);
    const double maxAbs = std::max({std::abs(a.r), std::abs(a.g), std::abs(a.b)});
    EXPECT_LE(std::abs(a.r - b.r), maxAbs / 255.5);
    EXPECT_LE(std::abs(a.b - b.b), maxAbs / 255.5);
  }
}

// Half storage, the default (`auto`), keeps every coefficient within 2^-11 of itself
// and within 0.1 % of the peak, in half the memory of float32.
TEST(Storage, HalfIsWithinItsBoundOfEveryCoefficient) {
  EXPECT_EQ(parseStorageKind("auto"), StorageKind::Half);
  EXPECT_EQ(toString(StorageKind::Half), "half");
  EXPECT_LT(storageErrorBound(StorageKind::Half), 1e-3);
  EXPECT_GT(storageErrorBound(StorageKind::SignedRgbe), 1e-3);  // why auto is not rgbe
  // Exact halves come back exactly; a tie rounds to even; subnormals are kept.
  for (float x : {0.0f, 1.0f, -2.5f, 65504.0f, 0x1p-14f, 0x1p-24f, -0x1p-20f, 1000.0f})
    EXPECT_EQ(halfToFloat(floatToHalf(x)), x) << x;
  EXPECT_EQ(halfToFloat(floatToHalf(1.0f + 0x1p-11f)), 1.0f);                // tie, to even
  EXPECT_EQ(halfToFloat(floatToHalf(1.0f + 3 * 0x1p-11f)), 1.0f + 0x1p-9f);  // tie, to even (up)
  EXPECT_EQ(halfToFloat(floatToHalf(1.0f + 0x1.8p-11f)), 1.0f + 0x1p-10f);   // above the tie
  EXPECT_THROW(floatToHalf(1e5f), Error);
  // Values over 12 decades, both signs: within 2^-11 relative, or 2^-39 of the peak.
  Rng rng(4);
  std::vector<float> v(3 * 4000);
  double peak = 0;
  for (float& x : v) {
    x = static_cast<float>((rng.uniform() < 0.3 ? -1 : 1) * std::pow(10.0, 3 - 12 * rng.uniform()));
    peak = std::max(peak, std::abs(static_cast<double>(x)));
  }
  const PixelStore h(v, StorageKind::Half);
  EXPECT_EQ(h.bytes(), v.size() * 2);
  double worst = 0;
  for (size_t i = 0; i < v.size() / 3; ++i) {
    const Color c = h.get(i);
    for (size_t k = 0; k < 3; ++k) {
      const double a = v[3 * i + k], err = std::abs(c[k] - a);
      ASSERT_LE(err, std::max(0x1p-11 * std::abs(a), 0x1p-39 * peak)) << a;
      ASSERT_TRUE(a * c[k] >= 0) << "sign lost";
      worst = std::max(worst, err / peak);
    }
  }
  EXPECT_LT(worst, 1e-3);
  const LightFieldGeometry g = smallGeometry();
  EXPECT_EQ(makeSpanLightField(g, {}, testCoefficients, StorageKind::Half).memoryBytes(),
            g.viewCount() * g.pixelsPerView() * 6);
}

}  // namespace luxfield
