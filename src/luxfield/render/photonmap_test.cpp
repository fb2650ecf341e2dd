#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>

#include "luxfield/lightfield/format.h"
#include "luxfield/photometry/export.h"
#include "luxfield/render/pathtracer.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/render/scene.h"
#include "luxfield/sampling/sampling_testutil.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"

namespace luxfield {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::unique_ptr<Scene> sceneFrom(const json& j) {
  const fs::path d = fs::temp_directory_path() / "luxfield_photon_test";
  fs::create_directories(d);
  return parseScene(j, d, "test.json");
}

json diffuse(double a) { return {{"type", "diffuse"}, {"albedo", a}}; }

// A room of albedo a lit by a point light, with a box inside (the region test's scene).
json room(double albedo, bool withBox, double power = 3) {
  json shapes = {{{"type", "box"},
                  {"min", {0, 0, 0}},
                  {"max", {1, 1, 1}},
                  {"inward", true},
                  {"material", "wall"}}};
  if (withBox)
    shapes.push_back({{"type", "box"},
                      {"min", {0.55, 0, 0.4}},
                      {"max", {0.85, 0.35, 0.7}},
                      {"material", "wall"}});
  return {{"camera",
           {{"eye", {0.5, 0.5, 0.02}},
            {"target", {0.5, 0.45, 1}},
            {"fov", 80},
            {"resolution", {32, 24}}}},
          {"materials", {{"wall", diffuse(albedo)}}},
          {"shapes", shapes},
          {"lights", {{{"type", "point"}, {"position", {0.35, 0.85, 0.5}}, {"power", power}}}}};
}

Color totalIrradiance(const PhotonMaps& m, Vec3 p, Vec3 n, const DensityOptions& o) {
  return m.direct.irradiance(p, n, o) + m.global.irradiance(p, n, o) +
         m.caustic.irradiance(p, n, o);
}

TEST(PhotonMap, KdTreeFindsTheTrueNearestNeighbours) {
  Rng rng(1);
  std::vector<Photon> ph(5000);
  for (Photon& p : ph)
    p = {{rng.uniform(), rng.uniform(), rng.uniform()}, {0, 0, -1}, {0, 0, 1}, Color(1), 0};
  const PhotonMap map(ph);
  DensityOptions o;
  o.k = 20;
  o.maxRadius = 10;
  o.tangentPlane = false;
  PhotonMap::Neighbours nb;
  for (int t = 0; t < 50; ++t) {
    const Vec3 x(rng.uniform(), rng.uniform(), rng.uniform());
    map.nearest(x, {0, 0, 1}, o, nb);
    std::vector<double> all;
    for (const Photon& p : ph) all.push_back(dot(p.p - x, p.p - x));
    std::sort(all.begin(), all.end());
    // The 19 nearest, and the radius through the 20th (left out of the estimate: on its edge).
    ASSERT_EQ(nb.index.size(), 19u);
    for (size_t i = 0; i < 19; ++i) ASSERT_NEAR(nb.dist2[i], all[i], 1e-6);  // float positions
    ASSERT_NEAR(nb.radius2, all[19], 1e-6);
  }
}

// Every kernel integrates to 1 over the disc, so each estimates a uniform density without bias
// (the k-th photon on the disc's edge left out, as for the box); beside a light's edge (photons
// on one side only) the kernels that fall to 0 at the disc's edge read less of the light across it.
TEST(PhotonMap, EveryKernelEstimatesAUniformDensityAndTheTaperedOnesLeakLessAcrossAnEdge) {
  Rng rng(9);
  std::vector<Photon> uniform(400000), half;
  for (Photon& p : uniform) {
    p = {{2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 0}, {0, 0, -1}, {0, 0, 1}, Color(1), 0};
    if (p.p.x < 0) half.push_back(p);
  }
  const PhotonMap map(uniform), edge(half);
  const double density = 400000 / 4.0;  // photons of power 1 per m^2
  double leak[3];
  for (DensityKernel kernel :
       {DensityKernel::Box, DensityKernel::Epanechnikov, DensityKernel::Cone}) {
    DensityOptions o;
    o.k = 32;
    o.kernel = kernel;
    double sum = 0, sumEdge = 0;
    const int n = 4000;
    for (int t = 0; t < n; ++t) {
      const Vec3 x(rng.uniform() - 0.5, rng.uniform() - 0.5, 0);
      sum += map.irradiance(x, {0, 0, 1}, o).g / density;
      // 5 mm beyond the edge: the disc of 32 photons has a radius of about 10 mm inside.
      sumEdge += edge.irradiance({0.005, x.y, 0}, {0, 0, 1}, o).g / density;
    }
    EXPECT_NEAR(sum / n, 1, 0.015) << "kernel " << static_cast<int>(kernel);
    leak[static_cast<int>(kernel)] = sumEdge / n;
  }
  EXPECT_GT(leak[0], 0.05);  // the box's blur across the edge
  // Measured: box 0.31 of the light inside, Epanechnikov 0.25, cone 0.23.
  EXPECT_LT(leak[1], 0.9 * leak[0]);
  EXPECT_LT(leak[2], 0.85 * leak[0]);
}

// Final gathering's points are photons: a photon always lies at such a query, and counted it
// makes the estimate (k - 1) / (k - 2) of the density (with the k-th on the disc's edge left
// out). irradianceWithout leaves the subset's photons out and weighs the others by
// 1 / (1 - share): at the subset's photons and anywhere else it reads the density.
TEST(PhotonMap, TheIrradianceWithoutASubsetLeavesItsPhotonsOutAndReadsTheDensity) {
  Rng rng(10);
  std::vector<Photon> ph(400000);
  for (Photon& p : ph)
    p = {{2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 0}, {0, 0, -1}, {0, 0, 1}, Color(1), 0};
  const PhotonMap map(ph);
  const PhotonMap* const maps[] = {&map};
  const PhotonSubset subset[] = {PhotonSubset(0.25, 7)};
  const double density = 400000 / 4.0;
  size_t inSubset = 0;
  for (uint32_t i = 0; i < map.size(); ++i) inSubset += subset[0].contains(i);
  EXPECT_NEAR(static_cast<double>(inSubset) / static_cast<double>(map.size()), 0.25, 0.003);
  for (DensityKernel kernel : {DensityKernel::Box, DensityKernel::Epanechnikov}) {
    DensityOptions o;
    o.k = 16;
    o.kernel = kernel;
    double with = 0, without = 0, elsewhere = 0;
    int n = 0;
    for (uint32_t i = 0; i < map.size(); i += 7) {
      const Vec3 x = map.photon(i).p;
      if (!subset[0].contains(i) || std::abs(x.x) > 0.9 || std::abs(x.y) > 0.9) continue;
      with += map.irradiance(x, {0, 0, 1}, o).g / density;
      without += PhotonMap::irradianceWithout(maps, subset, x, {0, 0, 1}, o).g / density;
      elsewhere +=
          PhotonMap::irradianceWithout(
              maps, subset, {1.8 * rng.uniform() - 0.9, 1.8 * rng.uniform() - 0.9, 0}, {0, 0, 1}, o)
              .g /
          density;
      ++n;
    }
    // Counted, the photon adds 1 / 14 (box) or 2 / 14 (Epanechnikov, which weighs it 2).
    EXPECT_NEAR(with / n, kernel == DensityKernel::Box ? 15.0 / 14 : 16.0 / 14, 0.015)
        << static_cast<int>(kernel);
    EXPECT_NEAR(without / n, 1, 0.015) << static_cast<int>(kernel);
    EXPECT_NEAR(elsewhere / n, 1, 0.015) << static_cast<int>(kernel);
  }
  EXPECT_THROW(PhotonSubset(0.6, 1), Error);
}

// Final gathering reads the irradiance at the nearest point. Where the points and their estimates
// depend on the same photons, the lookups read low: a point with few photons around it also has
// few points around it, so it answers for more of the surface, and its estimate is low by the same
// chance. Measured here with one map of 600,000 photons: every 4th photon as a point, each
// estimate leaving out only its own photon , read 0.971 of the density,
// every 20th 0.984, and alike with the points chosen at random; the cloister's indirect light read
// 1.6 % dark with 500,000 points and 3.4 % with 2 M. Points at a random subset, estimated from the
// photons outside it, read 0.999 and 1.001 here (150,000 and 30,000 points).
TEST(IrradiancePoints, LookupsReadAUniformDensityWithoutBias) {
  Rng rng(11);
  std::vector<Photon> direct(300000), global(300000);
  for (std::vector<Photon>* v : {&direct, &global})
    for (Photon& p : *v)
      p = {{2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 0}, {0, 0, -1}, {0, 0, 1}, Color(1), 0};
  PhotonMaps maps;
  maps.direct = PhotonMap(direct);
  maps.global = PhotonMap(global);
  DensityOptions o;
  o.k = 32;
  // The photons' own density in the queries' square (their count there, not its expectation).
  double inside = 0;
  for (const std::vector<Photon>* v : {&direct, &global})
    for (const Photon& p : *v) inside += std::abs(p.p.x) < 0.8 && std::abs(p.p.y) < 0.8;
  const double density = inside / (1.6 * 1.6);
  for (size_t points : {size_t{150000}, size_t{30000}}) {
    const IrradiancePoints irr(maps, points, 0.5, o);
    EXPECT_NEAR(static_cast<double>(irr.size()), static_cast<double>(points),
                4 * std::sqrt(static_cast<double>(points)));
    double sum = 0;
    const int n = 200000;
    for (int t = 0; t < n; ++t)
      sum += irr.lookup({1.6 * rng.uniform() - 0.8, 1.6 * rng.uniform() - 0.8, 0}, {0, 0, 1}).g;
    EXPECT_NEAR(sum / n / density, 1, 0.006) << points << " points";
    // The other side of the plane has no points.
    EXPECT_TRUE(irr.lookup({0, 0, 0}, {0, 0, -1}).isBlack());
  }
}

// Final gathering's lookups (k = 1, one-sided, 3D distance) take their own descent: the nearest
// photon arriving from the query's side, or none within the radius.
TEST(PhotonMap, NearestOneIsTheTrueNearestFacingPhoton) {
  Rng rng(2);
  std::vector<Photon> ph(20000);
  for (Photon& p : ph) {
    const bool down = rng.uniform() < 0.5;
    p = {{rng.uniform(), rng.uniform(), 0.1 * rng.uniform()},
         {0, 0, down ? -1.0 : 1.0},
         {0, 0, down ? 1.0 : -1.0},
         Color(1),
         0};
  }
  const PhotonMap map(ph);
  DensityOptions o;
  o.k = 1;
  o.maxRadius = 0.02;
  o.tangentPlane = false;
  PhotonMap::Neighbours nb;
  int none = 0;
  for (int t = 0; t < 2000; ++t) {
    // Some queries well above the slab: nothing within the radius.
    const Vec3 x(rng.uniform(), rng.uniform(), t % 10 == 0 ? 0.2 : 0.1 * rng.uniform());
    const Vec3 n(0, 0, t % 2 == 0 ? 1.0 : -1.0);
    map.nearest(x, n, o, nb);
    double best = o.maxRadius * o.maxRadius;
    bool found = false;
    for (const Photon& p : ph) {
      const double d2 = dot(p.p - x, p.p - x);
      if (dot(p.d, n) < 0 && d2 <= best) {
        best = d2;
        found = true;
      }
    }
    ASSERT_EQ(nb.index.size(), found ? 1u : 0u) << "query " << t;
    ASSERT_NEAR(nb.radius2, best, 1e-6);
    if (!found) {
      ++none;
      continue;
    }
    ASSERT_NEAR(nb.dist2[0], best, 1e-6);
    ASSERT_LT(dot(map.direction(nb.index[0]), n), 0);  // from the query's side
  }
  EXPECT_GT(none, 100);
}

// The map keeps each photon's direction, normal, power and light with its position through the
// tree's reordering, from several parts; several maps searched together count what their union
// would.
TEST(PhotonMap, StoredPhotonsKeepTheirRecordsAndSeveralMapsEstimateAsTheirUnion) {
  Rng rng(4);
  auto make = [&](int light, size_t n) {
    std::vector<Photon> ph(n);
    for (Photon& p : ph) {
      const Vec3 x(rng.uniform(), rng.uniform(), rng.uniform());
      // Direction, normal and power are functions of the position, so any mix-up shows.
      const Vec3 d = normalize(Vec3(x.x - 0.5, x.y - 0.5, -1.0));
      p = {x, d, -d, Color(x.x, x.y, x.z + 1), light};
    }
    return ph;
  };
  const std::vector<std::vector<Photon>> parts = {make(0, 3000), make(1, 5000)};
  auto check = [](const PhotonMap& map) {
    for (size_t i = 0; i < map.size(); ++i) {
      const Photon p = map.photon(i);
      const Vec3 d = normalize(Vec3(p.p.x - 0.5, p.p.y - 0.5, -1.0));
      ASSERT_NEAR(dot(p.d, d), 1, 1e-6) << i;
      ASSERT_NEAR(dot(p.n, -d), 1, 1e-6) << i;
      ASSERT_NEAR(p.power.r, p.p.x, 1e-6) << i;
      ASSERT_NEAR(p.power.b, p.p.z + 1, 1e-6) << i;
      ASSERT_TRUE(p.light == 0 || p.light == 1);
      ASSERT_EQ(map.light(i), p.light);
    }
  };
  const PhotonMap both(parts);
  ASSERT_EQ(both.size(), 8000u);
  check(both);
  int ones = 0;
  for (size_t i = 0; i < both.size(); ++i) ones += both.light(i);
  EXPECT_EQ(ones, 5000);
  // The estimate among several maps is that of the map built from all their photons at once:
  // the same photons counted (both passes, one- and two-sided, k = 1 to 64, with an empty map
  // among them and the larger map first or last).
  const PhotonMap a(parts[0]), b(parts[1]), empty;
  const PhotonMap* const orders[][3] = {{&a, &b, &empty}, {&empty, &b, &a}};
  for (const auto& maps : orders)
    for (const int k : {1, 16, 64})
      for (const bool oneSided : {false, true}) {
        DensityOptions o;
        o.k = k;
        o.oneSided = oneSided;
        for (int t = 0; t < 50; ++t) {
          const Vec3 x(rng.uniform(), rng.uniform(), rng.uniform());
          const Vec3 n = normalize(Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 1.0));
          const Color e1 = PhotonMap::irradiance(maps, x, n, o), e2 = both.irradiance(x, n, o);
          ASSERT_GT(e2.g, 0) << t;
          ASSERT_NEAR(e1.g, e2.g, 1e-9 * e2.g)
              << "k " << k << (oneSided ? " one-sided " : " two-sided ") << t;
        }
      }
}

TEST(PhotonMap, ClosedRoomIdentity) {
  setQuiet(true);
  for (double albedo : {0.5, 0.8}) {
    auto scene = sceneFrom(room(albedo, false));
    const PhotonMaps maps =
        tracePhotons(*scene, {.direct = 400000, .global = 400000, .caustic = 0}, 7);
    DensityOptions o;
    o.k = 100;
    Rng rng(3);
    double sum = 0;
    const int n = 3000;
    for (int i = 0; i < n; ++i) {
      const int face = static_cast<int>(rng.uniform() * 6), axis = face / 2;
      Vec3 p, nrm;
      p[axis] = face % 2;
      p[(axis + 1) % 3] = rng.uniform();
      p[(axis + 2) % 3] = rng.uniform();
      nrm[axis] = face % 2 == 0 ? 1 : -1;
      sum += totalIrradiance(maps, p, nrm, o).r / n;
    }
    const double expected = 3.0 / (6 * (1 - albedo));
    std::printf("[ room ] albedo %.1f: photon map %.4g, P / (A (1 - a)) %.4g\n", albedo, sum,
                expected);
    EXPECT_NEAR(sum, expected, 0.03 * expected) << "albedo " << albedo;
  }
}

TEST(PhotonMap, AgreesWithThePathTracerRegionByRegion) {
  setQuiet(true);
  auto scene = sceneFrom(room(0.6, true));
  const Image ref = renderPath(*scene, {.spp = 1024, .seed = 1});
  PhotonRenderOptions o;
  o.photons = {.direct = 300000, .global = 300000, .caustic = 0};
  o.spp = 8;
  o.gatherRays = 64;
  o.direct = DirectMode::Sample;
  const Image pm = renderPhotonMap(*scene, o);
  // 4 x 3 regions of 8 x 8 pixels.
  double worst = 0;
  for (int ry = 0; ry < 3; ++ry)
    for (int rx = 0; rx < 4; ++rx) {
      double a = 0, b = 0;
      for (int y = ry * 8; y < ry * 8 + 8; ++y)
        for (int x = rx * 8; x < rx * 8 + 8; ++x) {
          a += pm.at(x, y, 0);
          b += ref.at(x, y, 0);
        }
      worst = std::max(worst, std::abs(a / b - 1));
    }
  std::printf("[ regions ] worst region of 12: %.2f %%\n", 100 * worst);
  EXPECT_LT(worst, 0.03);
}

// The direct map's estimate within directRadius: in the box's umbra (no direct light at all,
// by the path tracer's one-bounce image), the k-nearest discs reach across the shadow's edge
// into the light; within a small radius they do much less, and the lit floor keeps its light.
TEST(PhotonMap, TheDirectRadiusKeepsTheLightOutOfTheShadow) {
  setQuiet(true);
  json j = room(0.6, true);
  j["camera"]["resolution"] = {64, 48};
  auto scene = sceneFrom(j);
  const Image direct = renderPath(*scene, {.spp = 16, .maxDepth = 1, .seed = 1});
  PhotonRenderOptions o;
  o.photons = {.direct = 200000, .global = 0, .caustic = 0};
  o.spp = 4;
  o.direct = DirectMode::Map;
  o.finalGather = false;
  o.density.k = 32;
  const Image wide = renderPhotonMap(*scene, o);
  o.directRadius = 0.01;
  const Image sharp = renderPhotonMap(*scene, o);
  double umbraWide = 0, umbraSharp = 0, litWide = 0, litSharp = 0, lit = 0;
  int umbra = 0;
  for (int y = 0; y < direct.height(); ++y)
    for (int x = 0; x < direct.width(); ++x) {
      if (direct.at(x, y, 0) == 0) {
        ++umbra;
        umbraWide += wide.at(x, y, 0);
        umbraSharp += sharp.at(x, y, 0);
      } else {
        lit += direct.at(x, y, 0);
        litWide += wide.at(x, y, 0);
        litSharp += sharp.at(x, y, 0);
      }
    }
  ASSERT_GT(umbra, 50);
  EXPECT_GT(umbraWide, 0);
  EXPECT_LT(umbraSharp, 0.5 * umbraWide);
  // The lit pixels: within 5 % of the path tracer either way (a 1 cm disc holds enough photons).
  EXPECT_NEAR(litWide / lit, 1, 0.05);
  EXPECT_NEAR(litSharp / lit, 1, 0.05);
  std::printf(
      "[ umbra ] %d pixels: %.3g (k-nearest) against %.3g (within 1 cm), lit %.4f and %.4f of the "
      "path tracer\n",
      umbra, umbraWide, umbraSharp, litWide / lit, litSharp / lit);
}

// Relative error of the sums over blocks of bw x bh pixels (channel 0), the worst block.
double worstBlock(const Image& a, const Image& b, int bw, int bh) {
  double worst = 0;
  for (int y0 = 0; y0 + bh <= a.height(); y0 += bh)
    for (int x0 = 0; x0 + bw <= a.width(); x0 += bw) {
      double sa = 0, sb = 0;
      for (int y = y0; y < y0 + bh; ++y)
        for (int x = x0; x < x0 + bw; ++x) {
          sa += a.at(x, y, 0);
          sb += b.at(x, y, 0);
        }
      if (sb > 0) worst = std::max(worst, std::abs(sa / sb - 1));
    }
  return worst;
}

// The paper's direct mode (direct light from the direct photon map) below a block's lit top edge
// (a review reported 8 % in the worst region and +35 % in the pixel row under the edge, photons of
// the top face counted on the front face). With the light in front of the block (top and front
// both lit, so those photons pass the one-sided test), the estimates at edges count photons of
// their own surface only (normals within 60 degrees) and divide by the part of the disc on the
// surface (the chord found by bisection): the worst region 2.91 % -> 1.40 % (12 regions of 8 x 8
// at 32 x 24), the worst 8 x 1 strip 6.08 % either way (it is not at the edge).
TEST(PhotonMap, TheDirectMapAgreesWithThePathTracerBelowAConvexEdge) {
  setQuiet(true);
  json j = room(0.6, true);
  j["lights"][0]["position"] = {0.45, 0.85, 0.15};
  auto scene = sceneFrom(j);
  const Image ref = renderPath(*scene, {.spp = 1024, .seed = 1});
  PhotonRenderOptions o;
  o.photons = {.direct = 400000, .global = 300000, .caustic = 0};
  o.spp = 8;
  o.gatherRays = 64;
  o.direct = DirectMode::Map;
  const Image pm = renderPhotonMap(*scene, o);
  const double regions = worstBlock(pm, ref, 8, 8), strips = worstBlock(pm, ref, 8, 1);
  std::printf("[ direct map ] worst region of 12: %.2f %%, worst 8 x 1 strip: %.2f %%\n",
              100 * regions, 100 * strips);
  EXPECT_LT(regions, 0.025);
  EXPECT_LT(strips, 0.08);
  o.edgeCorrection = false;
  const Image whole = renderPhotonMap(*scene, o);
  std::printf(
      "[ direct map ] without the edge correction (every photon, the whole disc): worst region "
      "%.2f %%, strip %.2f %%\n",
      100 * worstBlock(whole, ref, 8, 8), 100 * worstBlock(whole, ref, 8, 1));
}

// A plate in empty space, lit by a spot light: every disc within a k-nearest radius of its open
// edges has no surface beyond them, yet pi r^2 divided the estimate. Measured: the plate 0.984 of
// the path tracer's light, its outer ring of pixels (within 0.2-0.5 of a disc's radius of the
// edge) 0.67. With the edge correction, dividing by the part of the disc on the plate (the chord
// found by bisection): 0.995 and 0.958 (0.94 with whole eighths of the disc).
TEST(PhotonMap, TheDirectMapReadsTheLightUpToAnOpenEdge) {
  setQuiet(true);
  const json j = {{"camera",
                   {{"eye", {0, 0, 0.5}},
                    {"target", {0, 0, 0}},
                    {"up", {0, 1, 0}},
                    {"fov", 30},
                    {"resolution", {256, 256}}}},
                  {"materials", {{"plate", diffuse(0.5)}}},
                  {"shapes",
                   {{{"type", "quad"},
                     {"corner", {-0.1, -0.1, 0}},
                     {"edge1", {0.2, 0, 0}},
                     {"edge2", {0, 0.2, 0}},
                     {"material", "plate"}}}},
                  {"lights",
                   {{{"type", "spot"},
                     {"position", {0, 0, 0.3}},
                     {"direction", {0, 0, -1}},
                     {"intensity", 1},
                     {"angle", 35},
                     {"inner", 30}}}}};
  auto scene = sceneFrom(j);
  const Image ref = renderPath(*scene, {.spp = 16, .maxDepth = 1, .seed = 1});
  PhotonRenderOptions o;
  o.photons = {.direct = 100000, .global = 0, .caustic = 0};
  o.spp = 4;
  o.gatherRays = 1;
  o.direct = DirectMode::Map;
  o.density.k = 32;
  const Image corrected = renderPhotonMap(*scene, o);
  o.edgeCorrection = false;
  const Image plain = renderPhotonMap(*scene, o);
  // The whole plate, and its outer ring of pixels (their centres within 1.6 pixels of an edge,
  // all of each pixel on the plate).
  const Camera& cam = scene->camera;
  double all[3] = {0, 0, 0}, ring[3] = {0, 0, 0};
  int ringPixels = 0;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x) {
      const double v[3] = {ref.at(x, y, 0), corrected.at(x, y, 0), plain.at(x, y, 0)};
      for (int c = 0; c < 3; ++c) all[c] += v[c];
      SurfaceHit h;
      double t = 0;
      if (!scene->intersect(cam.generate(x + 0.5, y + 0.5, {0.5, 0.5}), h, t)) continue;
      const double pixel = 2 * 0.5 * std::tan(15 * kPi / 180) / 256,
                   edge = 0.1 - std::max(std::abs(h.p.x), std::abs(h.p.y));
      if (edge < 0.6 * pixel || edge > 1.6 * pixel) continue;
      ++ringPixels;
      for (int c = 0; c < 3; ++c) ring[c] += v[c];
    }
  ASSERT_GT(ringPixels, 100);
  std::printf(
      "[ open edge ] plate: %.4f corrected, %.4f divided by pi r^2; outer ring (%d pixels): %.4f "
      "and %.4f\n",
      all[1] / all[0], all[2] / all[0], ringPixels, ring[1] / ring[0], ring[2] / ring[0]);
  EXPECT_NEAR(all[1] / all[0], 1, 0.012);
  EXPECT_NEAR(ring[1] / ring[0], 1, 0.06);
  // The same photons without it: darker by what the edges lost.
  EXPECT_GT(all[1] / all[0] - all[2] / all[0], 0.006);
  EXPECT_GT(ring[1] / ring[0] - ring[2] / ring[0], 0.15);
}

// Light that reaches a diffuse surface over glossy walls: final gathering reflected the
// precomputed irradiance with albedo(), 0 for glossy, so gather rays that met a glossy wall
// returned nothing. Now they take its direct light and go on by its BSDF.
TEST(PhotonMap, FinalGatheringSeesLightOverGlossyWalls) {
  setQuiet(true);
  json j = room(0.6, true);
  j["materials"]["gloss"] = {{"type", "glossy"}, {"reflectance", 0.8}, {"roughness", 0.3}};
  for (const double x : {0.002, 0.998})
    j["shapes"].push_back({{"type", "quad"},
                           {"corner", {x, 0.0, 0.0}},
                           {"edge1", {0, 0, 1}},
                           {"edge2", {0, 1, 0}},
                           {"material", "gloss"}});
  auto scene = sceneFrom(j);
  const Image ref = renderPath(*scene, {.spp = 1024, .seed = 1});
  PhotonRenderOptions o;
  o.photons = {.direct = 300000, .global = 300000, .caustic = 0};
  o.spp = 8;
  o.gatherRays = 64;
  o.direct = DirectMode::Sample;
  const double worst = worstBlock(renderPhotonMap(*scene, o), ref, 8, 8);
  std::printf("[ glossy walls ] worst region of 12: %.2f %%\n", 100 * worst);
  EXPECT_LT(worst, 0.03);
}

TEST(PhotonMap, OneSidedSearchStopsLeaksThroughAThinWall) {
  setQuiet(true);
  // Two rooms split by a zero-thickness wall at x = 0.5; the light is in the left one.
  auto scene =
      sceneFrom({{"camera", {{"eye", {0.5, 0.5, 0.02}}, {"target", {0.5, 0.5, 1}}}},
                 {"materials", {{"wall", diffuse(0.7)}}},
                 {"shapes",
                  {{{"type", "box"},
                    {"min", {0, 0, 0}},
                    {"max", {1, 1, 1}},
                    {"inward", true},
                    {"material", "wall"}},
                   {{"type", "quad"},
                    {"corner", {0.5, 0, 0}},
                    {"edge1", {0, 1, 0}},
                    {"edge2", {0, 0, 1}},
                    {"material", "wall"}}}},
                 {"lights", {{{"type", "point"}, {"position", {0.3, 0.5, 0.5}}, {"power", 1}}}}});
  const PhotonMaps maps =
      tracePhotons(*scene, {.direct = 200000, .global = 200000, .caustic = 0}, 2);
  DensityOptions oneSided, twoSided;
  oneSided.k = twoSided.k = 64;
  twoSided.oneSided = false;
  double lit = 0, darkOne = 0, darkTwo = 0;
  for (double y : {0.3, 0.5, 0.7})
    for (double z : {0.3, 0.5, 0.7}) {
      lit += totalIrradiance(maps, {0.5, y, z}, {-1, 0, 0}, oneSided).r;
      darkOne += totalIrradiance(maps, {0.5, y, z}, {1, 0, 0}, oneSided).r;
      darkTwo += totalIrradiance(maps, {0.5, y, z}, {1, 0, 0}, twoSided).r;
    }
  // Measured (docs/PHOTONS.md): the plain search lends the dark side about half the lit side's
  // light.
  EXPECT_LT(darkOne, 0.01 * lit);
  EXPECT_GT(darkTwo, 0.2 * lit);
  std::printf("[ leak ] lit %.4g, dark side one-sided %.4g, two-sided %.4g\n", lit / 9, darkOne / 9,
              darkTwo / 9);
}

TEST(PhotonMap, TangentPlaneDistanceInCornersAndOnCurvedSurfaces) {
  setQuiet(true);
  // Direct photons only, a point light: the true irradiance is I cos / r^2.
  const Vec3 light(0.5, 0.9, 0.5);
  const double I = 1 / (4 * kPi);
  auto scene = sceneFrom(
      {{"camera", {{"eye", {0.5, 0.5, 0.02}}, {"target", {0.5, 0.5, 1}}}},
       {"materials", {{"wall", diffuse(0.7)}}},
       {"shapes",
        {{{"type", "box"},
          {"min", {0, 0, 0}},
          {"max", {1, 1, 1}},
          {"inward", true},
          {"material", "wall"}},
         {{"type", "sphere"},
          {"centre", {0.5, 0.3, 0.5}},
          {"radius", 0.15},
          {"material", "wall"}}}},
       {"lights", {{{"type", "point"}, {"position", {light.x, light.y, light.z}}, {"power", 1}}}}});
  const PhotonMaps maps = tracePhotons(*scene, {.direct = 300000, .global = 0, .caustic = 0}, 5);
  DensityOptions tangent, plain, paper;
  tangent.k = plain.k = paper.k = 200;
  plain.tangentPlane = false;
  paper.tangentMinCos = 0;  // the paper's rule for every photon, grazing ones too
  auto truth = [&](Vec3 p, Vec3 n) {
    const Vec3 d = light - p;
    const double r2 = dot(d, d);
    return I * std::max(0.0, dot(d, n) / std::sqrt(r2)) / r2;
  };
  // Corner: floor points 1 cm from the wall x = 0.
  double cornerT = 0, cornerP = 0;
  int nc = 0;
  for (double z = 0.1; z < 0.9; z += 0.1) {
    const Vec3 p(0.01, 0, z), n(0, 1, 0);
    const double t = truth(p, n);
    cornerT += maps.direct.irradiance(p, n, tangent).r / t - 1;
    cornerP += maps.direct.irradiance(p, n, plain).r / t - 1;
    ++nc;
  }
  // Curved: the sphere's lit cap.
  double curvedT = 0, curvedP = 0, curvedPaper = 0, cornerPaper = 0;
  int ns = 0;
  for (double z = 0.1; z < 0.9; z += 0.1)
    cornerPaper +=
        maps.direct.irradiance({0.01, 0, z}, {0, 1, 0}, paper).r / truth({0.01, 0, z}, {0, 1, 0}) -
        1;
  cornerPaper /= nc;
  for (double th = 0.1; th < 1.2; th += 0.15)
    for (double ph = 0; ph < 2 * kPi; ph += kPi / 3) {
      const Vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
      const Vec3 p = Vec3(0.5, 0.3, 0.5) + n * 0.15;
      const double t = truth(p, n);
      curvedT += std::abs(maps.direct.irradiance(p, n, tangent).r / t - 1);
      curvedP += std::abs(maps.direct.irradiance(p, n, plain).r / t - 1);
      curvedPaper += std::abs(maps.direct.irradiance(p, n, paper).r / t - 1);
      ++ns;
    }
  cornerT /= nc;
  cornerP /= nc;
  curvedT /= ns;
  curvedP /= ns;
  curvedPaper /= ns;
  std::printf(
      "[ bias ] corner mean error: tangent %+.3f, paper's tangent %+.3f, plain %+.3f; curved mean "
      "|error|: "
      "tangent %.3f, paper's tangent %.3f, plain %.3f\n",
      cornerT, cornerPaper, cornerP, curvedT, curvedPaper, curvedP);
  EXPECT_LT(cornerP, -0.05);                              // the plain estimate darkens the corner
  EXPECT_LT(std::abs(cornerT), 0.5 * std::abs(cornerP));  // the tangent plane distance much less
  // On a sphere the plain 3D ball cuts exactly pi r^2 of surface (Archimedes), so there is no
  // curvature darkening to remove; the paper's projection of grazing photons adds error, which
  // the grazing fallback removes (docs/PHOTONS.md records the figures).
  EXPECT_LT(curvedT, curvedPaper);
  EXPECT_LT(curvedT, curvedP + 0.03);
}

TEST(PhotonMap, TheThreeDirectModesAgreeWithThePathTracerOnTheScreen) {
  setQuiet(true);
  const fs::path lfPath = fs::temp_directory_path() / "luxfield_photon_test" / "beam.lf.exr";
  fs::create_directories(lfPath.parent_path());
  writeLightField(lfPath, testing::testLightField(testing::Kind::Beam, "bellq", 2, 2));
  const json j = {{"camera",
                   {{"type", "orthographic"},
                    {"eye", {0, 0, 0.06}},
                    {"target", {0, 0, 1}},
                    {"width", 0.08},
                    {"resolution", {16, 16}}}},
                  {"materials", {{"screen", diffuse(0.8)}}},
                  {"shapes",
                   {{{"type", "quad"},
                     {"corner", {-1, -1, 0.12}},
                     {"edge1", {2, 0, 0}},
                     {"edge2", {0, 2, 0}},
                     {"material", "screen"}}}},
                  {"lights", {{{"type", "lightfield"}, {"file", lfPath.string()}}}}};
  auto scene = sceneFrom(j);
  const Image ref = renderPath(*scene, {.spp = 512, .seed = 2});
  double refSum = 0;
  for (float v : ref.data()) refSum += v;
  std::vector<double> sums;
  for (DirectMode mode : {DirectMode::Map, DirectMode::Sample, DirectMode::Guided}) {
    PhotonRenderOptions o;
    o.photons = {.direct = 400000, .global = 1000, .caustic = 0};
    o.direct = mode;
    o.spp = 64;
    o.gatherRays = 1;
    o.density.k = 50;
    o.density.maxRadius = 0.01;
    const Image img = renderPhotonMap(*scene, o);
    double sum = 0, num = 0, den = 0;
    for (size_t i = 0; i < img.data().size(); ++i) {
      sum += img.data()[i];
      num += (img.data()[i] - ref.data()[i]) * (img.data()[i] - ref.data()[i]);
      den += ref.data()[i] * ref.data()[i];
    }
    std::printf("[ screen ] direct %s: sum %+.2f %% of the path tracer's, relative RMSE %.3f\n",
                toString(mode).c_str(), 100 * (sum / refSum - 1), std::sqrt(num / den));
    EXPECT_NEAR(sum, refSum, 0.03 * refSum) << toString(mode);
    EXPECT_LT(std::sqrt(num / den), 0.08) << toString(mode);
    sums.push_back(sum);
  }
  EXPECT_NEAR(sums[0], sums[1], 0.04 * sums[1]);
  EXPECT_NEAR(sums[2], sums[1], 0.04 * sums[1]);
}

TEST(PhotonMap, Tm25RayFilesAreLightSources) {
  setQuiet(true);
  // The beam light field's own photons as a TM-25 file light the screen as the light field does.
  const fs::path dir = fs::temp_directory_path() / "luxfield_photon_test";
  fs::create_directories(dir);
  const LightField lf = testing::testLightField(testing::Kind::Beam, "bellq", 2, 2);
  writeLightField(dir / "beam2.lf.exr", lf);
  const EmissionSampler sampler(lf);
  writeTm25(dir / "beam.tm25", emitRays(sampler, {.count = 400000, .seed = 4}));
  auto screen = [&](const json& light) {
    return json{{"camera",
                 {{"type", "orthographic"},
                  {"eye", {0, 0, 0.06}},
                  {"target", {0, 0, 1}},
                  {"width", 0.08},
                  {"resolution", {8, 8}}}},
                {"materials", {{"screen", diffuse(0.8)}}},
                {"shapes",
                 {{{"type", "quad"},
                   {"corner", {-1, -1, 0.12}},
                   {"edge1", {2, 0, 0}},
                   {"edge2", {0, 2, 0}},
                   {"material", "screen"}}}},
                {"lights", {light}}};
  };
  auto rays = sceneFrom(screen({{"type", "tm25"}, {"file", (dir / "beam.tm25").string()}}));
  auto field =
      sceneFrom(screen({{"type", "lightfield"}, {"file", (dir / "beam2.lf.exr").string()}}));
  EXPECT_NEAR(rays->lights[0]->power().r, lf.totalFlux()[0], 1e-4 * lf.totalFlux()[0]);
  PhotonRenderOptions o;
  o.photons = {.direct = 200000, .global = 0, .caustic = 0};
  o.direct = DirectMode::Map;
  o.finalGather = false;
  o.spp = 16;
  o.density.k = 100;
  o.density.maxRadius = 0.01;
  const Image a = renderPhotonMap(*rays, o), b = renderPhotonMap(*field, o);
  double sa = 0, sb = 0;
  for (size_t i = 0; i < a.data().size(); ++i) {
    sa += a.data()[i];
    sb += b.data()[i];
  }
  EXPECT_NEAR(sa, sb, 0.03 * sb);
  EXPECT_THROW(PathTracer(*rays, 8), Error);
}

// Quasi-random photons (PhotonNumbers::QuasiRandom) are unbiased and read the light with less
// noise than random ones: a floor lit by a point light (two of the light's numbers) and by an area
// light (all four), eight photon sets of each kind. Figures on a 20 cm patch: the flux of the
// photons that land on it (its expectation is exact), and the mean of the direct map's estimates
// (k = 32) at 25 points in it, each against the true irradiance (a quadrature over the light).
// The estimates with the epanechnikov kernel read both kinds without bias; with the box kernel,
// whose (k - 1) / (pi r^2) is exact for random photons, the evenly spread quasi-random ones read
// about 1 / (2k) low (measured: -2.3 % for the point light, where the epanechnikov kernel reads
// -0.65 %, the light's own curvature over the disc).
TEST(PhotonMap, QuasiRandomPhotonsReadTheLightWithoutBiasAndWithLessNoise) {
  setQuiet(true);
  struct Case {
    json light;
    std::function<double(Vec3)> truth;  // irradiance on the floor (normal +y)
  };
  const Vec3 point(0.45, 0.6, 0.55);
  const double I = 1 / (4 * kPi);
  const Vec3 corner(0.35, 0.7, 0.4), e1(0.3, 0, 0), e2(0, 0, 0.2);
  const double L = 1;
  const std::vector<Case> cases = {
      {{{"type", "point"}, {"position", {point.x, point.y, point.z}}, {"power", 1}},
       [&](Vec3 p) {
         const Vec3 d = point - p;
         const double r2 = dot(d, d);
         return I * d.y / std::sqrt(r2) / r2;
       }},
      {{{"type", "area"},
        {"corner", {corner.x, corner.y, corner.z}},
        {"edge1", {e1.x, e1.y, e1.z}},
        {"edge2", {e2.x, e2.y, e2.z}},
        {"radiance", L}},
       [&](Vec3 p) {  // the quad faces -y (edge1 x edge2): L cos cos' / r^2 over it, midpoint rule
         constexpr int n = 96;
         double sum = 0;
         for (int i = 0; i < n; ++i)
           for (int j = 0; j < n; ++j) {
             const Vec3 d = corner + e1 * ((i + 0.5) / n) + e2 * ((j + 0.5) / n) - p;
             const double r2 = dot(d, d);
             sum += d.y * d.y / (r2 * r2);
           }
         return L * sum * length(e1) * length(e2) / (n * n);
       }}};
  const double x0 = 0.4, z0 = 0.4, side = 0.2;
  for (size_t c = 0; c < cases.size(); ++c) {
    auto scene = sceneFrom({{"camera", {{"eye", {0.5, 0.5, 0.02}}, {"target", {0.5, 0.5, 1}}}},
                            {"materials", {{"wall", diffuse(0.5)}}},
                            {"shapes",
                             {{{"type", "box"},
                               {"min", {0, 0, 0}},
                               {"max", {1, 1, 1}},
                               {"inward", true},
                               {"material", "wall"}}}},
                            {"lights", {cases[c].light}}});
    // The true flux onto the patch, and the true irradiance at the 25 points.
    double trueFlux = 0;
    constexpr int q = 40;
    for (int i = 0; i < q; ++i)
      for (int j = 0; j < q; ++j)
        trueFlux += cases[c].truth({x0 + side * (i + 0.5) / q, 0, z0 + side * (j + 0.5) / q});
    trueFlux *= side * side / (q * q);
    DensityOptions tapered, box;
    tapered.k = box.k = 32;
    tapered.kernel = DensityKernel::Epanechnikov;
    std::array<std::array<double, 3>, 2> mean{},
        spread{};  // [numbers][flux, estimate, box estimate]
    for (const PhotonNumbers numbers : {PhotonNumbers::Random, PhotonNumbers::QuasiRandom}) {
      const size_t m = numbers == PhotonNumbers::QuasiRandom;
      constexpr int seeds = 8;
      std::array<std::vector<double>, 3> v;
      for (int seed = 1; seed <= seeds; ++seed) {
        const PhotonMaps maps = tracePhotons(*scene, {.direct = 20000, .global = 0, .caustic = 0},
                                             static_cast<uint64_t>(seed), 32, numbers);
        double flux = 0;
        for (size_t i = 0; i < maps.direct.size(); ++i) {
          const Vec3 p = maps.direct.position(i);
          if (p.y < 1e-6 && p.x >= x0 && p.x < x0 + side && p.z >= z0 && p.z < z0 + side)
            flux += maps.direct.power(i).r;
        }
        double estimate = 0, boxEstimate = 0;
        for (int i = 0; i < 5; ++i)
          for (int j = 0; j < 5; ++j) {
            const Vec3 p(x0 + side * (i + 0.5) / 5, 0, z0 + side * (j + 0.5) / 5);
            estimate += maps.direct.irradiance(p, {0, 1, 0}, tapered).r / cases[c].truth(p) / 25;
            boxEstimate += maps.direct.irradiance(p, {0, 1, 0}, box).r / cases[c].truth(p) / 25;
          }
        v[0].push_back(flux / trueFlux);
        v[1].push_back(estimate);
        v[2].push_back(boxEstimate);
      }
      for (size_t f = 0; f < 3; ++f) {
        double s = 0, s2 = 0;
        for (double x : v[f]) s += x;
        mean[m][f] = s / seeds;
        for (double x : v[f]) s2 += (x - mean[m][f]) * (x - mean[m][f]);
        spread[m][f] = std::sqrt(s2 / (seeds - 1));
      }
    }
    std::printf(
        "[ quasi-random ] %s light: patch flux random %.4f +- %.4f, quasi-random %.4f +- %.4f; "
        "epanechnikov "
        "estimates random %.4f +- %.4f, quasi-random %.4f +- %.4f; box estimates random %.4f +- "
        "%.4f, quasi-random "
        "%.4f +- %.4f\n",
        c == 0 ? "point" : "area", mean[0][0], spread[0][0], mean[1][0], spread[1][0], mean[0][1],
        spread[0][1], mean[1][1], spread[1][1], mean[0][2], spread[0][2], mean[1][2], spread[1][2]);
    // Unbiased (the random sets' means are within their own noise, 0.05 / sqrt(8) per figure)...
    EXPECT_NEAR(mean[1][0], 1, 0.012);
    EXPECT_NEAR(mean[1][1], 1, 0.015);
    EXPECT_NEAR(mean[0][0], 1, 0.06);
    EXPECT_NEAR(mean[0][1], 1, 0.06);
    // ... and at most half as noisy (measured: a third to a half).
    EXPECT_LT(spread[1][0], 0.5 * spread[0][0]);
    EXPECT_LT(spread[1][1], 0.6 * spread[0][1]);
  }
}

// The light's pick is the sequence's fifth dimension: with quasi-random photons each light of a
// closed room (two point lights and a spot light, none in another's way) gets its share of the
// photons to within a photon or two, so the direct map holds each light's power almost exactly
// (random picks: within the binomial noise, about 1 %).
TEST(PhotonMap, QuasiRandomPhotonsShareTheLightsByTheirPower) {
  setQuiet(true);
  auto scene = sceneFrom({{"camera", {{"eye", {0.5, 0.5, 0.02}}, {"target", {0.5, 0.5, 1}}}},
                          {"materials", {{"wall", diffuse(0.5)}}},
                          {"shapes",
                           {{{"type", "box"},
                             {"min", {0, 0, 0}},
                             {"max", {1, 1, 1}},
                             {"inward", true},
                             {"material", "wall"}}}},
                          {"lights",
                           {{{"type", "point"}, {"position", {0.3, 0.6, 0.5}}, {"power", 1}},
                            {{"type", "point"}, {"position", {0.7, 0.4, 0.5}}, {"power", 3}},
                            {{"type", "spot"},
                             {"position", {0.5, 0.8, 0.5}},
                             {"direction", {0, -1, 0}},
                             {"intensity", 2},
                             {"angle", 40}}}}});
  ASSERT_EQ(scene->lights.size(), 3u);
  constexpr int64_t n = 30000;
  std::array<std::array<double, 3>, 2> worst{};
  for (const PhotonNumbers numbers : {PhotonNumbers::Random, PhotonNumbers::QuasiRandom})
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      const PhotonMaps maps =
          tracePhotons(*scene, {.direct = n, .global = 0, .caustic = 0}, seed, 32, numbers);
      EXPECT_EQ(maps.direct.size(), static_cast<size_t>(n));  // a closed room: every photon lands
      std::array<double, 3> power{};
      for (size_t i = 0; i < maps.direct.size(); ++i)
        power[static_cast<size_t>(maps.direct.light(i))] += maps.direct.power(i).r;
      for (size_t l = 0; l < 3; ++l) {
        const double e = std::abs(power[l] / scene->lights[l]->power().r - 1);
        auto& w = worst[numbers == PhotonNumbers::QuasiRandom][l];
        w = std::max(w, e);
      }
    }
  std::printf(
      "[ shares ] worst |power / light's power - 1| over four seeds: random %.4f %.4f %.4f, "
      "quasi-random %.5f %.5f %.5f\n",
      worst[0][0], worst[0][1], worst[0][2], worst[1][0], worst[1][1], worst[1][2]);
  for (size_t l = 0; l < 3; ++l) {
    EXPECT_LT(worst[1][l], 0.002) << "light " << l;
    EXPECT_LT(worst[0][l], 0.05) << "light " << l;
  }
  EXPECT_GT(std::max({worst[0][0], worst[0][1], worst[0][2]}), 0.005);  // random picks do scatter
}

TEST(PhotonMap, DeterministicForASeedWhateverTheThreads) {
  setQuiet(true);
  auto scene = sceneFrom(room(0.6, true));
  PhotonRenderOptions o;
  o.photons = {.direct = 20000, .global = 20000, .caustic = 0};
  o.spp = 1;
  o.gatherRays = 8;
  setThreadCount(1);
  const Image a = renderPhotonMap(*scene, o);
  setThreadCount(2);
  const Image b = renderPhotonMap(*scene, o);
  setThreadCount(0);
  EXPECT_EQ(a.data(), b.data());
}

}  // namespace
}  // namespace luxfield
