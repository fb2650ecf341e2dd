// Importing a ray set (a TM-25 file's rays) into the basis: a ray set drawn from a light field in
// the span comes back as that light field up to the rays' own noise (which the import
// estimates); the automatic geometry covers a model's beam and reports the flux it leaves out;
// the rays' own binned irradiance conserves flux and keeps row 0 at the top.
#include "luxfield/acquire/rays.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/acquire_testutil.h"
#include "luxfield/acquire/plan.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

using testing::relativeL2;

// Rays with u, v uniform over the S region the basis supports cover and s, t uniform over the
// global M grid, each carrying L d^2 / R^4 dA_S dA_M / N (the two-plane measure of its flux):
// an unbiased ray set of the light field.
RayList raysOf(const LightField& lf, int64_t n, uint64_t seed) {
  const LightFieldGeometry& g = lf.geometry();
  const auto [lo, hi] = lf.basis().primal.support();
  const double u0 = g.uView(0) + lo * g.du, u1 = g.uView(g.Nu - 1) + hi * g.du;
  const double v0 = g.vView(0) + lo * g.dv, v1 = g.vView(g.Nv - 1) + hi * g.dv;
  const double s0 = g.s0(), s1 = s0 + g.globalWidth() * g.ds, t0 = g.t0(),
               t1 = t0 + g.globalHeight() * g.dt;
  const double area = (u1 - u0) * (v1 - v0) * (s1 - s0) * (t1 - t0);
  RayList r;
  Rng rng(seed);
  for (int64_t i = 0; i < n; ++i) {
    const TwoPlaneRay tp{u0 + (u1 - u0) * rng.uniform(), v0 + (v1 - v0) * rng.uniform(),
                         s0 + (s1 - s0) * rng.uniform(), t0 + (t1 - t0) * rng.uniform()};
    const auto L = lf.radianceUnclamped(tp, Reconstruction::Exact);
    if (L[0] == 0 && L[1] == 0 && L[2] == 0) continue;
    const Vec3 d(tp.s - tp.u, tp.t - tp.v, g.d);
    const double R2 = dot(d, d), w = g.d * g.d / (R2 * R2) * area / static_cast<double>(n);
    const Vec3 dir = d / std::sqrt(R2);
    // Start 1 mm before S, as a real source does.
    r.origins.push_back(Vec3(tp.u, tp.v, g.zS) - dir * (1e-3 / dir.z));
    r.directions.push_back(dir);
    r.flux.push_back({L[0] * w, L[1] * w, L[2] * w});
  }
  return r;
}

}  // namespace

TEST(ImportRays, ARaySetOfALightFieldInTheSpanComesBackAsThatLightField) {
  const LightFieldGeometry g = testing::smallGeometry();
  const LightField truth =
      makeSpanLightField(g, {}, beamCoefficients(4e-3, 0.15, g.d, 0.05, -0.03));
  const RayList rays = raysOf(truth, 1500000, 3);
  RayImportPlan plan;
  plan.geometry = g;
  RayImportOptions options;
  options.maxAngle = 1.5;  // keep every ray
  RayImportReport rep;
  const LightField lf = importRays(rays, plan, options, "W/m^2", "span", {}, &rep);
  const double actual = relativeL2(lf.viewData(), truth.viewData());
  RecordProperty("difference", std::to_string(actual));
  RecordProperty("noise", std::to_string(rep.relativeNoise));
  // Exact up to the rays' own noise, which the import estimates.
  EXPECT_LT(actual, 1.3 * rep.relativeNoise + 1e-3);
  EXPECT_GT(actual, 0.7 * rep.relativeNoise);
  const auto f = lf.totalFlux(), t = truth.totalFlux();
  EXPECT_NEAR(f[0], t[0], 0.01 * t[0]);
  // A projection averages the noise down: a bias would show there.
  ProjectionSpec p;
  p.distance = g.zS + 0.5 * g.d;
  p.width = p.height = 0.02;
  p.resX = p.resY = 8;
  const double onPlane = relativeRmseY(project(lf, p), project(truth, p));
  RecordProperty("projection", std::to_string(onPlane));
  EXPECT_LT(onPlane, 0.02);
  EXPECT_EQ(lf.info().provenance["import"]["views"][0], g.Nu);
}

TEST(ImportRays, AutomaticGeometryCoversABeamAndReportsWhatItLeavesOut) {
  // A 10 mm disc emitting a 40 degree cone, plus 1 % of its flux going backward and 2 % at 85
  // degrees.
  const auto cone = makeConeBeam(0.01, 40 * kPi / 180);
  Rng rng(5);
  constexpr int64_t kN = 400000;
  RayList rays;
  double total = 0;
  for (int64_t i = 0; i < kN; ++i) {
    const auto e = cone->sample(rng);
    ASSERT_TRUE(e.has_value());
    rays.origins.push_back(e->origin);
    rays.directions.push_back(e->direction);
    rays.flux.push_back({e->power[0] / kN, e->power[1] / kN, e->power[2] / kN});
    total += e->power[0] / kN;
  }
  const double steep = std::sin(85 * kPi / 180);
  rays.origins.push_back({0, 0, 0});
  rays.directions.push_back({0, 0, -1});
  rays.flux.push_back({0.01 * total / 0.97, 0.01 * total / 0.97, 0.01 * total / 0.97});
  rays.origins.push_back({0, 0, 0});
  rays.directions.push_back({steep, 0, std::cos(85 * kPi / 180)});
  rays.flux.push_back({0.02 * total / 0.97, 0.02 * total / 0.97, 0.02 * total / 0.97});
  const RayImportOptions options;
  const RayImportPlan plan = planRayImport(rays, options);
  EXPECT_NEAR(plan.backwardShare, 0.01, 1e-6);
  EXPECT_NEAR(plan.steepShare, 0.02, 1e-6);
  EXPECT_NEAR(plan.sourceSize, 0.01, 2e-4);
  const LightFieldGeometry& g = plan.geometry;
  EXPECT_GT(g.zS, 0);
  // The views cover the disc, the windows its cone.
  EXPECT_LE(g.uView(0), -0.005);
  EXPECT_GE(g.uView(g.Nu - 1), 0.005);
  EXPECT_NEAR(plan.slopeX, std::tan(20 * kPi / 180), 0.02);
  RayImportReport rep;
  const LightField lf = importRays(rays, plan, options, "W/m^2", "cone", {}, &rep);
  EXPECT_NEAR(rep.capturedFlux[0], 0.97 * (total / 0.97) * 1.0, 0.01 * total);  // the kept flux
  // Its projection against the model's truth and against the rays' own binned irradiance.
  ProjectionSpec p;
  p.distance = 0.3;
  p.width = p.height = 0.3;
  p.resX = p.resY = 12;
  GroundTruthSpec gt;
  gt.plane = p;
  gt.targetRelativeRmse = 0.01;
  const Image truth = projectLuminaire(*cone, gt).irradiance;
  const RayProjection binned = projectRays(rays, p);
  const double eRays = relativeRmseY(binned.irradiance, truth),
               eLf = relativeRmseY(project(lf, p), truth);
  RecordProperty("rays_vs_truth", std::to_string(eRays));
  RecordProperty("lf_vs_truth", std::to_string(eLf));
  EXPECT_LT(eRays, 3 * binned.relativeNoise + 0.02);
  EXPECT_LT(eLf, 0.15);  // a hard-edged cone, blurred by the basis at this grid
}

TEST(ImportRays, BinnedRaysConserveFluxAndKeepRowZeroAtTheTop) {
  RayList rays;
  for (int i = 0; i < 100; ++i) {
    rays.origins.push_back({0, 0, 0});
    rays.directions.push_back(normalize(Vec3(0, 0.7, 1)));  // to +y: the top half
    rays.flux.push_back({1, 2, 3});
  }
  rays.origins.push_back({0, 0, 2});  // starts beyond the plane
  rays.directions.push_back({0, 0, 1});
  rays.flux.push_back({5, 5, 5});
  ProjectionSpec p;
  p.distance = 1;
  p.width = p.height = 2;
  p.resX = p.resY = 4;
  const RayProjection r = projectRays(rays, p);
  EXPECT_EQ(r.raysOnPlane, 100);
  EXPECT_EQ(r.counts.at(2, 0, 0), 100);  // y = 0.7 m: row 0 holds y in [0.5, 1]
  EXPECT_NEAR(r.irradiance.at(2, 0, 1), 200 / 0.25, 1e-9);
  EXPECT_EQ(r.minRaysLit, 100);
  EXPECT_NEAR(r.relativeNoise, 0.1, 1e-9);  // equal rays: 1 / sqrt(n)
}

TEST(ImportRays, BadRaySetsAreRefused) {
  RayList none;
  EXPECT_THROW(planRayImport(none, {}), Error);
  RayList back;
  back.origins = {{0, 0, 0}};
  back.directions = {{0, 0, -1}};
  back.flux = {{1, 1, 1}};
  EXPECT_THROW(planRayImport(back, {}), Error);
  RayList deep = back;
  deep.origins = {{0, 0, -0.5}};
  deep.directions = {{0, 0, 1}};
  RayImportOptions o;
  o.gap = 0.01;  // S would be at z = -0.49 m: behind the front plane
  EXPECT_THROW(planRayImport(deep, o), Error);
  o = {};
  o.lost = 0.7;
  EXPECT_THROW(planRayImport(deep, o), Error);
}

// Finite in, infinite out: rays of 1e34 W (or one of 1e30 W among a thousand of 1 W) are finite,
// but their irradiance on M's pixels overflows the light field's floats. Refused with the
// largest ray's flux, never written as a file that luxfield then refuses to read.
TEST(ImportRays, FluxThatOverflowsTheLightFieldIsRefused) {
  for (const bool single : {false, true}) {
    SCOPED_TRACE(single ? "one ray of 1e30 W" : "rays of 1e34 W");
    Rng rng(9);
    RayList rays;
    for (int i = 0; i < 1000; ++i) {
      rays.origins.push_back({0.002 * (rng.uniform() - 0.5), 0.002 * (rng.uniform() - 0.5), 0});
      rays.directions.push_back(
          normalize(Vec3(0.4 * (rng.uniform() - 0.5), 0.4 * (rng.uniform() - 0.5), 1)));
      const double f = single ? (i == 500 ? 1e30 : 1.0) : 1e34;
      rays.flux.push_back({f, f, f});
    }
    const RayImportOptions options;
    const RayImportPlan plan = planRayImport(rays, options);
    try {
      (void)importRays(rays, plan, options, "W/m^2", "huge", {});
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(single ? "1e+30 W" : "1e+34 W"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace luxfield
