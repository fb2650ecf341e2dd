#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/photometry/export.h"
#include "luxfield/render/pathtracer.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/render/scene.h"
#include "luxfield/sampling/sampling_testutil.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/warp.h"

namespace luxfield {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / "luxfield_render_test";
  fs::create_directories(d);
  return d;
}

std::unique_ptr<Scene> sceneFrom(const json& j) { return parseScene(j, tempDir(), "test.json"); }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The beam light field of the sampling tests, written once.
const fs::path& beamFile() {
  static const fs::path p = [] {
    const fs::path f = tempDir() / "beam.lf.exr";
    writeLightField(f, testing::testLightField(testing::Kind::Beam, "bellq", 2, 2));
    fs::remove(f.string() + ".sampler");
    return f;
  }();
  return p;
}

json cameraOrtho(double z, double width, int res) {
  return {{"type", "orthographic"},
          {"eye", {0, 0, z}},
          {"target", {0, 0, z + 1}},
          {"width", width},
          {"resolution", {res, res}}};
}

json screenScene(double distance, const json& light, double width, int res) {
  return {{"camera", cameraOrtho(0.5 * distance, width, res)},
          {"materials", {{"screen", {{"type", "diffuse"}, {"albedo", 0.8}}}}},
          {"shapes",
           {{{"type", "quad"},
             {"corner", {-50, -50, distance}},
             {"edge1", {100, 0, 0}},
             {"edge2", {0, 100, 0}},
             {"material", "screen"}}}},
          {"lights", {light}}};
}

// Two renders with different seeds give the noise of one: ||a - b|| / sqrt(2).
struct NoisyComparison {
  double error, noise;  // relative to the reference, for the mean of the two renders
};
NoisyComparison compareNoisy(const Image& a, const Image& b, const Image& ref, double scale) {
  double diff = 0, err = 0, den = 0;
  for (size_t i = 0; i < a.data().size(); ++i) {
    const double x = a.data()[i] * scale, y = b.data()[i] * scale, r = ref.data()[i];
    diff += (x - y) * (x - y);
    err += (0.5 * (x + y) - r) * (0.5 * (x + y) - r);
    den += r * r;
  }
  // The mean of two has half the variance of one: noise(mean) = ||a - b|| / 2.
  return {std::sqrt(err / den), 0.5 * std::sqrt(diff / den)};
}

double relativeRmse(const Image& a, const Image& b, double scaleA) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.data().size(); ++i) {
    const double x = a.data()[i] * scaleA, y = b.data()[i];
    num += (x - y) * (x - y);
    den += y * y;
  }
  return std::sqrt(num / den);
}

// ---- the closed room -----------------------------------------------------------------------

TEST(PathTracer, ClosedRoomIrradianceIsPowerOverAreaTimesOneMinusAlbedo) {
  for (double albedo : {0.5, 0.8}) {
    const double P = 3.0;
    auto scene = sceneFrom(
        {{"camera", {{"eye", {0.5, 0.5, 0.1}}, {"target", {0.5, 0.5, 1}}}},
         {"materials", {{"wall", {{"type", "diffuse"}, {"albedo", albedo}}}}},
         {"shapes",
          {{{"type", "box"},
            {"min", {0, 0, 0}},
            {"max", {1, 1, 1}},
            {"inward", true},
            {"material", "wall"}}}},
         {"lights", {{{"type", "point"}, {"position", {0.3, 0.6, 0.45}}, {"power", P}}}}});
    const PathTracer pt(*scene, 200);
    Rng rng(5);
    const int points = 4000, dirs = 8;
    double sum = 0;
    for (int i = 0; i < points; ++i) {
      // A uniform point on the six walls.
      const int face = static_cast<int>(rng.uniform() * 6);
      const double a = rng.uniform(), b = rng.uniform();
      const int axis = face / 2;
      const double side = face % 2;
      Vec3 p, n;
      p[axis] = side;
      p[(axis + 1) % 3] = a;
      p[(axis + 2) % 3] = b;
      n[axis] = side == 0 ? 1 : -1;
      double E = pt.deltaIrradiance(p, n).r;
      const Frame f = Frame::fromNormal(n);
      for (int k = 0; k < dirs; ++k) {
        const Vec3 d = f.toWorld(sampleCosineHemisphere({rng.uniform(), rng.uniform()}));
        E += kPi * pt.Li({p + n * 1e-6, d, 0, 1e30}, rng).r / dirs;
      }
      sum += E / points;
    }
    const double expected = P / (6 * (1 - albedo));
    EXPECT_NEAR(sum, expected, 0.02 * expected) << "albedo " << albedo;
  }
}

// ---- screens -------------------------------------------------------------------------------
//
// Handedness (docs/SCENE.md): scenes are right-handed, so a camera beside the luminaire looking
// along +z with +y up has +x on its left; `project` draws the plane in its own coordinates (x
// to the right, y up: as seen from beyond it, looking back along -z). The render of a lit
// screen is therefore project's image mirrored left-right, which these tests check with a light
// field and a luminaire that are not symmetric.

Image mirroredLeftRight(const Image& a) {
  Image m(a.width(), a.height(), a.channels());
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      for (int c = 0; c < a.channels(); ++c) m.at(x, y, c) = a.at(a.width() - 1 - x, y, c);
  return m;
}

TEST(PathTracer, ScreenRenderOfALightFieldIsItsProjection) {
  const double distance = 0.12, width = 0.08;
  const int res = 24;
  auto scene = sceneFrom(
      screenScene(distance, {{"type", "lightfield"}, {"file", beamFile().string()}}, width, res));
  const Image img = renderPath(*scene, {.spp = 256, .seed = 3});
  ProjectionSpec spec;
  spec.distance = distance;
  spec.width = spec.height = width;
  spec.resX = spec.resY = res;
  const Image truth = project(readLightField(beamFile()), spec);
  // A diffuse screen of albedo 0.8 shows radiance 0.8 E / pi; the beam is tilted towards +x and -y.
  EXPECT_LT(relativeRmse(img, mirroredLeftRight(truth), kPi / 0.8), 0.03);
  EXPECT_GT(relativeRmse(img, truth, kPi / 0.8), 0.1);  // the orientation is tested
}

// A measurement with negative coefficients (a quarter of them): the scene light reads its
// non-negative field (the default), so the path-traced screen is albedo / pi times that field's
// projection, with both the impostor's radiance and light sampling (no rescale factor).
TEST(PathTracer, ScreenRenderOfANegativeMeasurementIsItsNonNegativeProjection) {
  const fs::path file = tempDir() / "negative.lf.exr";
  writeLightField(file, testing::testLightField(testing::Kind::Negative, "bellq", 2, 2));
  fs::remove(file.string() + ".sampler");
  const double distance = 0.09, width = 0.08;
  const int res = 8;
  auto scene = sceneFrom(
      screenScene(distance, {{"type", "lightfield"}, {"file", file.string()}}, width, res));
  const Image img = renderPath(*scene, {.spp = 8192, .seed = 5});
  ProjectionSpec spec;
  spec.distance = distance;
  spec.width = spec.height = width;
  spec.resX = spec.resY = res;
  const Image truth = mirroredLeftRight(
      project(readLightField(file, StorageKind::Float32, FieldReconstruction::NonNegative), spec));
  const double e = relativeRmse(img, truth, kPi / 0.8);
  // The render's own noise: two seeds apart, over sqrt 2.
  const Image other = renderPath(*scene, {.spp = 8192, .seed = 6});
  const double noise = relativeRmse(img, other, 1.0) / std::sqrt(2.0);
  EXPECT_LT(noise, 0.05);
  EXPECT_LT(e, 2 * noise + 0.005) << "noise " << noise;
  // The paper's clamp is read when asked; signed is refused (no light emits negative radiance).
  EXPECT_NO_THROW(sceneFrom(screenScene(
      distance, {{"type", "lightfield"}, {"file", file.string()}, {"reconstruction", "clamped"}},
      width, res)));
  EXPECT_NE(errorOf([&] {
              sceneFrom(screenScene(
                  distance,
                  {{"type", "lightfield"}, {"file", file.string()}, {"reconstruction", "signed"}},
                  width, res));
            }).find("signed"),
            std::string::npos);
  fs::remove(file.string() + ".sampler");
}

// `render --far-field`: the light field replaced by its own far field (a point light at the
// centre of S). S is 20 mm in front of the frame's origin and about 12 mm across: on a screen one
// source size beyond it the near field's extent shows and the two differ; at 100 sizes (1.2 m
// beyond S) they agree within the render's noise and the far field's 1-degree bins (which spill
// light across the window's sharp edge of the beam: the far field's only misses there).
TEST(Render, TheFarFieldDiffersNearTheLampAndAgreesFarAway) {
  setQuiet(true);
  const json light = {{"type", "lightfield"}, {"file", beamFile().string()}};
  auto compare = [&](double distance, double width, double& noise) {
    const json j = screenScene(distance, light, width, 12);
    const auto nearScene = parseScene(j, tempDir(), "near.json"),
               farScene = parseScene(j, tempDir(), "far.json", {.farField = true});
    EXPECT_EQ(farScene->farFieldLights, 1);
    EXPECT_EQ(farScene->lights[0]->kind(), "ies");
    const auto nearPower = nearScene->lights[0]->power(), farPower = farScene->lights[0]->power();
    EXPECT_NEAR(farPower.g / nearPower.g, 1, 0.002);  // the same flux, from one point
    const Image a = renderPath(*nearScene, {.spp = 512, .seed = 1}),
                b = renderPath(*nearScene, {.spp = 512, .seed = 2});
    const Image far = renderPath(*farScene, {.spp = 16, .seed = 1});
    Image mean = a;
    for (size_t i = 0; i < mean.data().size(); ++i)
      mean.data()[i] = 0.5f * (a.data()[i] + b.data()[i]);
    noise = 0.5 * relativeRmse(a, b, 1.0);  // of the mean of two
    return relativeRmse(far, mean, 1.0);
  };
  double nearNoise = 0, farNoise = 0;
  const double atNear = compare(0.032, 0.04, nearNoise), atFar = compare(1.22, 0.6, farNoise);
  std::printf(
      "[ far field ] against the near field: %.1f %% at 1 size (noise %.2f %%), %.2f %% at 100 "
      "sizes (noise %.2f %%)\n",
      100 * atNear, 100 * nearNoise, 100 * atFar, 100 * farNoise);
  EXPECT_GT(atNear, 0.15);
  EXPECT_GT(atNear, 10 * nearNoise);
  EXPECT_LT(atFar, 3 * farNoise + 0.02);
}

// Impostors neither block nor reflect, for every kind of ray: a wall behind a light field's S
// rectangle, lit by a point light, is seen through the rectangle. The render with the wall minus
// the render with a black wall is the wall's own light, which must equal the render of the wall
// without the light field (before the one rule, camera and bounce rays stopped at the rectangle:
// the wall was missing behind it).
TEST(Render, ImpostorsAreTransparentToCameraRaysInBothRenderers) {
  auto sceneOf = [&](double albedo, bool withLightField) {
    json lights =
        json::array({{{"type", "point"}, {"position", {0.004, 0.003, 0.3}}, {"intensity", 2.0}}});
    if (withLightField) lights.push_back({{"type", "lightfield"}, {"file", beamFile().string()}});
    return sceneFrom({{"camera",
                       {{"type", "orthographic"},
                        {"eye", {0, 0, 0.5}},
                        {"target", {0, 0, -0.5}},
                        {"width", 0.02},
                        {"resolution", {16, 16}}}},
                      {"materials", {{"wall", {{"type", "diffuse"}, {"albedo", albedo}}}}},
                      {"shapes",
                       {{{"type", "quad"},
                         {"corner", {-1, -1, -0.05}},
                         {"edge1", {2, 0, 0}},
                         {"edge2", {0, 2, 0}},
                         {"material", "wall"}}}},
                      {"lights", lights}});
  };
  const auto lit = sceneOf(0.8, true), black = sceneOf(0, true), alone = sceneOf(0.8, false);
  auto wallError = [](const Image& withWall, const Image& withBlackWall, const Image& wallAlone) {
    Image wall = withWall;
    for (size_t i = 0; i < wall.data().size(); ++i) wall.data()[i] -= withBlackWall.data()[i];
    return relativeRmse(wall, wallAlone, 1);
  };
  {
    const PathOptions o{.spp = 64, .seed = 2};
    EXPECT_LT(wallError(renderPath(*lit, o), renderPath(*black, o), renderPath(*alone, o)), 0.05);
  }
  {
    PhotonRenderOptions o;
    o.photons = {.direct = 0, .global = 2000, .caustic = 0};
    o.finalGather = false;
    o.spp = 16;
    EXPECT_LT(
        wallError(renderPhotonMap(*lit, o), renderPhotonMap(*black, o), renderPhotonMap(*alone, o)),
        0.05);
  }
}

TEST(PathTracer, ScreenRenderWithALuminaireLightIsItsGroundTruth) {
  // The slide projector at its focus plane: every aperture point reaches every lit screen point.
  const double distance = 1.0, width = 0.6;
  const int res = 24;
  auto scene = sceneFrom(
      screenScene(distance, {{"type", "luminaire"}, {"name", "slide-projector"}}, width, res));
  const Image img = renderPath(*scene, {.spp = 256, .seed = 4}),
              img2 = renderPath(*scene, {.spp = 256, .seed = 5});
  GroundTruthSpec gt;
  gt.plane.distance = distance;
  gt.plane.width = gt.plane.height = width;
  gt.plane.resX = gt.plane.resY = res;
  gt.targetRelativeRmse = 0.005;
  const GroundTruthResult r = projectLuminaire(*makeLuminaire("slide-projector"), gt);
  // Within the renders' own noise (measured from two seeds) and the ground truth's 0.5 %.
  const NoisyComparison c = compareNoisy(img, img2, mirroredLeftRight(r.irradiance), kPi / 0.8);
  EXPECT_LT(c.error, 1.5 * c.noise + 0.01) << "noise " << c.noise;
  EXPECT_LT(c.noise, 0.1);
}

TEST(PathTracer, FarIesLightAndFarLightFieldAgree) {
  const LightField lf = readLightField(beamFile());
  const EmissionSampler s(lf);
  const auto flux = lf.totalFlux();
  const IesProfile ies = farFieldIes(
      s,
      {.resolutionDeg = 1, .rays = 4000000, .luminousFlux = luminance(flux[0], flux[1], flux[2])});
  writeIes(tempDir() / "beam.ies", ies);
  const double size = std::max(ies.length, ies.width), distance = lf.geometry().zS + 40 * size,
               width = 0.3;
  const int res = 12;
  auto a = sceneFrom(
      screenScene(distance, {{"type", "lightfield"}, {"file", beamFile().string()}}, width, res));
  auto b = sceneFrom(screenScene(
      distance, {{"type", "ies"}, {"file", (tempDir() / "beam.ies").string()}}, width, res));
  const Image ia = renderPath(*a, {.spp = 256, .seed = 1}),
              ia2 = renderPath(*a, {.spp = 256, .seed = 2});
  const Image ib =
      renderPath(*b, {.spp = 256, .seed = 1});  // a point light: noise only from the pixel position
  // The light field is grey (R = G = B), the IES light's candela are its luminance.
  const NoisyComparison c = compareNoisy(ia, ia2, ib, 1.0);
  EXPECT_LT(c.error, 1.5 * c.noise + 0.02) << "noise " << c.noise;
}

// ---- powers: every light against an independent integral -----------------------------------

TEST(Lights, PowerEqualsAnIndependentIntegral) {
  Rng rng(9);
  // Point and spot: numerical quadrature of the intensity over the sphere, by light sampling
  // from points on a unit sphere around the light (E r^2 = I).
  auto sphereIntegral = [&](const Light& l, Vec3 centre) {
    const int n = 400, m = 800;
    double sum = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) {
        const double th = kPi * (i + 0.5) / n, ph = 2 * kPi * (j + 0.5) / m;
        const Vec3 w(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
        const auto s = l.sampleLi(centre + w * 2.0, {0.5, 0.5, 0.5});
        if (s) sum += s->Li.r * 4.0 * std::sin(th) * (kPi / n) * (2 * kPi / m);
      }
    return sum;
  };
  const auto point = makePointLight({1, 2, 3}, Color(2));
  EXPECT_NEAR(sphereIntegral(*point, {1, 2, 3}), point->power().r, 1e-3 * point->power().r);
  const auto spot =
      makeSpotLight({0, 0, 0}, {0.3, -1, 0.2}, Color(5), 40 * kPi / 180, 25 * kPi / 180);
  EXPECT_NEAR(sphereIntegral(*spot, {0, 0, 0}), spot->power().r, 2e-3 * spot->power().r);
  // IES: the same quadrature against the closed-form zonal integral.
  const IesProfile profile = readIes(fs::path(LUXFIELD_TEST_DATA) / "ies" / "1.ies");
  const auto ies = makeIesLight(std::make_shared<const IesProfile>(profile), Transform(), 1e-3);
  EXPECT_NEAR(sphereIntegral(*ies, {0, 0, 0}), ies->power().r, 3e-3 * ies->power().r);
  // Area light and light field: Monte Carlo over area x hemisphere of L cos, uniform directions.
  const auto area = makeAreaLight({0, 0, 0}, {0.5, 0, 0}, {0, 0.2, 0}, Color(3));
  {
    double sum = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const Vec3 p(rng.uniform() * 0.5, rng.uniform() * 0.2, 0);
      const double z = rng.uniform();  // uniform hemisphere: pdf 1 / 2 pi
      const double phi = 2 * kPi * rng.uniform(), r = std::sqrt(1 - z * z);
      const Vec3 w(r * std::cos(phi), r * std::sin(phi), z);
      // Radiance towards w, through the light's own sampling from a point along w.
      const auto s = area->sampleLi(p + w, {p.x / 0.5, p.y / 0.2, 0});
      if (s) sum += s->Li.r * z * 2 * kPi * 0.1 / n;
    }
    EXPECT_NEAR(sum, area->power().r, 0.01 * area->power().r);
  }
  {
    const LightField lf = readLightField(beamFile());
    const LightFieldGeometry& g = lf.geometry();
    double sum = 0;
    const int n = 400000;
    const double uw = (g.Nu + 1) * g.du, vw = (g.Nv + 1) * g.dv;
    for (int i = 0; i < n; ++i) {
      const Vec3 p(g.uView(0) - g.du + rng.uniform() * uw, g.vView(0) - g.dv + rng.uniform() * vw,
                   g.zS);
      const double z = rng.uniform(), phi = 2 * kPi * rng.uniform(), r = std::sqrt(1 - z * z);
      const Vec3 w(r * std::cos(phi), r * std::sin(phi), z);
      sum += lf.radiance(p, w)[0] * z * 2 * kPi * uw * vw / n;
    }
    EXPECT_NEAR(sum, lf.totalFlux()[0], 0.02 * lf.totalFlux()[0]);
  }
}

TEST(Lights, EmissionSamplingCarriesThePower) {
  const LightField lfData = readLightField(beamFile());
  auto lf = std::make_shared<const LightField>(lfData);
  auto sampler = std::make_shared<const EmissionSampler>(*lf);
  std::vector<std::unique_ptr<Light>> lights;
  lights.push_back(makePointLight({0, 0, 0}, Color(1, 2, 3)));
  lights.push_back(makeSpotLight({0, 0, 0}, {0, 0, 1}, Color(1), 0.5, 0.3));
  lights.push_back(makeAreaLight({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, Color(0.5)));
  lights.push_back(makeLightFieldLight(lf, sampler, Transform::translate({0, 1, 0}), 2.0));
  lights.push_back(makeLuminaireLight(std::shared_ptr<const Luminaire>(makeLuminaire("bike-light")),
                                      Transform(), 1.0));
  for (const auto& l : lights) {
    Rng rng(3);
    const int n = 200000;
    double sum = 0;
    for (int i = 0; i < n; ++i)
      if (auto e = l->sampleEmission(rng)) sum += e->power.r / n;
    EXPECT_NEAR(sum, l->power().r, 0.01 * l->power().r) << l->kind();
  }
}

TEST(Lights, LightSamplingPdfsAgreeWithPdfLiSoMisWeightsSumToOne) {
  const LightField lfData = readLightField(beamFile());
  auto lf = std::make_shared<const LightField>(lfData);
  auto sampler = std::make_shared<const EmissionSampler>(*lf);
  std::vector<std::unique_ptr<Light>> lights;
  lights.push_back(makeAreaLight({-0.5, 2, -0.5}, {1, 0, 0}, {0, 0, 1}, Color(1)));
  lights.push_back(
      makeLightFieldLight(lf, sampler, Transform::lookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0}), 1.0));
  lights.push_back(makeLuminaireLight(std::shared_ptr<const Luminaire>(makeLuminaire("maglite")),
                                      Transform(), 1.0));
  Rng rng(6);
  for (const auto& l : lights) {
    int checked = 0;
    for (int i = 0; i < 20000 && checked < 500; ++i) {
      const Vec3 x(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.2 + rng.uniform());
      const auto s = l->sampleLi(x, {rng.uniform(), rng.uniform(), rng.uniform()});
      if (!s) continue;
      ++checked;
      const double p = l->pdfLi(x, s->wi);
      ASSERT_NEAR(p, s->pdf, 1e-6 * s->pdf) << l->kind();
      const double bsdf = rng.uniform() * 3;
      ASSERT_NEAR(powerHeuristic(s->pdf, bsdf) + powerHeuristic(bsdf, s->pdf), 1, 1e-12);
    }
    EXPECT_GT(checked, 100) << l->kind();
  }
}

// ---- scenes --------------------------------------------------------------------------------

TEST(Scene, ObjWithMtlLoads) {
  const fs::path dir = tempDir();
  std::ofstream(dir / "tri.mtl") << "newmtl red\nKd 0.8 0.1 0.1\n";
  std::ofstream(dir / "tri.obj")
      << "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nf 2 4 3\n";
  auto scene =
      sceneFrom({{"camera", {{"eye", {0.3, 0.3, 1}}, {"target", {0.3, 0.3, 0}}}},
                 {"shapes", {{{"type", "obj"}, {"file", "tri.obj"}}}},
                 {"lights", {{{"type", "point"}, {"position", {0, 0, 1}}, {"intensity", 1}}}}});
  EXPECT_EQ(scene->primitiveCount(), 2u);
  SurfaceHit h;
  double t = 0;
  ASSERT_TRUE(scene->intersect({{0.3, 0.3, 1}, {0, 0, -1}, 0, 10}, h, t));
  EXPECT_NEAR(t, 1, 1e-6);
  ASSERT_NE(h.material, nullptr);
  EXPECT_NEAR(h.material->albedo({0, 0}).r, 0.8, 1e-6);
  EXPECT_NEAR(h.material->albedo({0, 0}).g, 0.1, 1e-6);
}

// A luminaire light's slide is opened relative to the scene file's folder, like every file a
// scene names (it was opened relative to the current folder).
TEST(Scene, ALuminaireSlideIsRelativeToTheSceneFile) {
  const fs::path d = tempDir() / "slide_scene";
  fs::create_directories(d);
  Image slide(8, 4, 3, 0.5f);
  slide.at(1, 1, 0) = 1.0f;
  writePng(d / "my_slide.png", slide);
  const json j = screenScene(
      1.0,
      {{"type", "luminaire"}, {"name", "slide-projector"}, {"params", {{"slide", "my_slide.png"}}}},
      0.6, 8);
  std::ofstream(d / "scene.json") << j.dump();
  ASSERT_NE(fs::current_path(), d);
  const auto scene = loadScene(d / "scene.json");
  ASSERT_EQ(scene->lights.size(), 1u);
  fs::remove_all(d);
}

// No camera sample of the built-in OBJ scene or the test room is NaN or infinite, in either
// renderer (they were dropped silently; now they are counted and reported).
TEST(Render, NoSampleIsNonFiniteOnTheBuiltInScenes) {
  setQuiet(true);
  auto obj = loadScene(fs::path(LUXFIELD_TEST_DATA).parent_path().parent_path() / "scenes" /
                       "cornell_obj.json");
  obj->camera.resX = obj->camera.resY = 24;
  PathRenderStats ps;
  (void)renderPath(*obj, {.spp = 16, .seed = 2}, &ps);
  EXPECT_EQ(ps.nonFinite, 0);
  PhotonRenderOptions o;
  o.photons = {.direct = 20000, .global = 20000, .caustic = 5000};
  o.spp = 2;
  o.gatherRays = 8;
  PhotonRenderStats st;
  (void)renderPhotonMap(*obj, o, &st);
  EXPECT_EQ(st.nonFinite, 0);
}

// The standard Cornell box OBJ renders as every published image shows it: the red wall (x = 556 mm)
// on the left, the green one (x = 0) on the right, seen from z = -800 mm looking along +z
// (the left-handed camera mirrored it).
TEST(Scene, TheCornellBoxObjRendersAsPublished) {
  setQuiet(true);
  auto scene = loadScene(fs::path(LUXFIELD_TEST_DATA).parent_path().parent_path() / "scenes" /
                         "cornell_obj.json");
  scene->camera.resX = scene->camera.resY = 24;
  const Image img = renderPath(*scene, {.spp = 16, .seed = 3});
  auto mean = [&](int x0, int x1, int c) {
    double s = 0;
    for (int y = 4; y < 20; ++y)
      for (int x = x0; x < x1; ++x) s += img.at(x, y, c);
    return s;
  };
  EXPECT_GT(mean(0, 3, 0), 2 * mean(0, 3, 1));      // left edge: red
  EXPECT_GT(mean(21, 24, 1), 2 * mean(21, 24, 0));  // right edge: green
}

// Face indices past the vertex, normal or texture lists (heap reads, garbage geometry)
// are an error naming the file, the face and the index.
TEST(Scene, ObjIndicesOutOfRangeAreRefused) {
  const fs::path dir = tempDir();
  const nlohmann::json cam = {{"eye", {0.3, 0.3, 1}}, {"target", {0.3, 0.3, 0}}};
  const nlohmann::json light = {{{"type", "point"}, {"position", {0, 0, 1}}, {"intensity", 1}}};
  for (const auto& [name, text, mention] :
       {std::tuple{"v.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "names vertex 9 of 3"},
        std::tuple{"n.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//5\n",
                   "names normal 5 of 1"},
        std::tuple{"t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/7 3/1\n",
                   "names texture coordinate 7 of 1"}}) {
    std::ofstream(dir / name) << text;
    const std::string e = errorOf([&] {
      sceneFrom(
          {{"camera", cam}, {"shapes", {{{"type", "obj"}, {"file", name}}}}, {"lights", light}});
    });
    EXPECT_NE(e.find(mention), std::string::npos) << e;
    EXPECT_NE(e.find(name), std::string::npos) << e;
  }
}

// A flag that is not true or false names its key ("inward": "yes" was an internal error).
TEST(Scene, AFlagThatIsNotABooleanNamesItsKey) {
  const nlohmann::json cam = {{"eye", {0.5, 0.5, 0.5}}, {"target", {0.5, 0.5, 0}}};
  const std::string e = errorOf([&] {
    sceneFrom({{"camera", cam},
               {"materials", {{"wall", {{"type", "diffuse"}, {"albedo", 0.5}}}}},
               {"shapes",
                {{{"type", "box"},
                  {"min", {0, 0, 0}},
                  {"max", {1, 1, 1}},
                  {"inward", "yes"},
                  {"material", "wall"}}}},
               {"lights", {{{"type", "point"}, {"position", {0.5, 0.5, 0.5}}, {"intensity", 1}}}}});
  });
  EXPECT_NE(e.find("inward: must be true or false"), std::string::npos) << e;
}

// Huge but finite coordinates are refused where they are read (Embree's assertion).
TEST(Scene, HugeCoordinatesAreRefusedNamingTheKey) {
  const std::string e = errorOf([&] {
    sceneFrom({{"camera", {{"eye", {1e30, 0, 0}}, {"target", {0, 0, 0}}}},
               {"materials", {{"wall", {{"type", "diffuse"}, {"albedo", 0.5}}}}},
               {"shapes",
                {{{"type", "box"}, {"min", {0, 0, 0}}, {"max", {1, 1, 1}}, {"material", "wall"}}}},
               {"lights", {{{"type", "point"}, {"position", {0.5, 0.5, 0.5}}, {"intensity", 1}}}}});
  });
  EXPECT_NE(e.find("camera.eye: 1e+30 is not a coordinate"), std::string::npos) << e;
}

// Meaningless values that were accepted or that made finite inputs infinite
// (class 2): a negative power, a sphere of 1e30 m (it vanished from the accelerator), a thin lens
// of 1e30 m (an Embree assertion aborted the process), a scale of 1e308 (an internal error about
// a distribution), a NaN vertex in an OBJ file (read as 0 without a word), /dev/zero as an OBJ
// file (read until memory ran out). Each names its key.
TEST(Scene, MeaninglessValuesAreRefusedNamingTheKey) {
  const json cam = {{"eye", {0, 0, 0}}, {"target", {0, 0, 1}}, {"resolution", {8, 8}}};
  const json mats = {{"w", {{"type", "diffuse"}, {"albedo", 0.5}}}};
  const json quad = {{"type", "quad"},
                     {"corner", {-1, -1, 1}},
                     {"edge1", {2, 0, 0}},
                     {"edge2", {0, 2, 0}},
                     {"material", "w"}};
  const json point = {{"type", "point"}, {"position", {0, 0, 0.5}}, {"power", 3}};
  auto scene = [&](const json& camera, const json& shape, const json& light) {
    return errorOf([&] {
      sceneFrom(
          {{"camera", camera}, {"materials", mats}, {"shapes", {shape}}, {"lights", {light}}});
    });
  };
  json negative = point;
  negative["power"] = -3;
  EXPECT_NE(scene(cam, quad, negative).find("lights[0].power: must not be negative, got -3"),
            std::string::npos);
  const json sphere = {
      {"type", "sphere"}, {"centre", {0, 0, 5}}, {"radius", 1e30}, {"material", "w"}};
  EXPECT_NE(scene(cam, sphere, point).find("shapes[0]: radius: 1e+30 m is more than 1e+07 m"),
            std::string::npos)
      << scene(cam, sphere, point);
  json lens = cam;
  lens["type"] = "thinlens";
  lens["aperture"] = 1e30;
  EXPECT_NE(scene(lens, quad, point).find("camera: aperture: 1e+30 m is more than"),
            std::string::npos)
      << scene(lens, quad, point);
  const json spot = {
      {"type", "spot"}, {"position", {0, 0, 0.5}}, {"direction", {0, 0, 1}}, {"intensity", 1}};
  json rolled = {
      {"type", "ies"},
      {"file", "none.ies"},
      {"transform", {{"position", {0, 0, 0.5}}, {"direction", {0, 0, 2}}, {"up", {0, 0, 1}}}}};
  EXPECT_NE(
      scene(cam, quad, rolled).find("lights[0].transform: up (0 0 1) is parallel to the direction"),
      std::string::npos)
      << scene(cam, quad, rolled);
  EXPECT_EQ(scene(cam, quad, spot), "");
  // Procedural shapes and an area light name their key (they named none).
  EXPECT_NE(scene(cam, {{"type", "cloister"}, {"arches", 1000}, {"material", "w"}}, point)
                .find("test.json: shapes[0]: arches: 1000 is not a whole number in 1-100"),
            std::string::npos);
  EXPECT_NE(scene(cam, {{"type", "crypt"}, {"tessellation", 1}, {"material", "w"}}, point)
                .find("shapes[0]: tessellation: 1 is not"),
            std::string::npos);
  const json flat = {{"type", "area"},
                     {"corner", {0, 0, 1}},
                     {"edge1", {1, 0, 0}},
                     {"edge2", {2, 0, 0}},
                     {"radiance", 1}};
  EXPECT_NE(scene(cam, quad, flat)
                .find("test.json: lights[0].edge1: area light: the edges must span a quad"),
            std::string::npos)
      << scene(cam, quad, flat);
  json scaled = point;
  scaled["scale"] = 1e308;
  EXPECT_NE(scene(cam, quad, scaled).find("lights[0]: the light's power is not finite"),
            std::string::npos)
      << scene(cam, quad, scaled);
  std::ofstream(tempDir() / "nan.obj") << "v 0 0 1\nv nan 0 1\nv 0 1 1\nf 1 2 3\n";
  const json obj = {{"type", "obj"}, {"file", "nan.obj"}, {"material", "w"}};
  EXPECT_NE(scene(cam, obj, point).find("nan.obj: line 2: 'nan' is not a finite number"),
            std::string::npos)
      << scene(cam, obj, point);
  std::ofstream(tempDir() / "inf.obj") << "v 0 0 1\nv 1e400 0 1\nv 0 1 1\nf 1 2 3\n";
  EXPECT_NE(scene(cam, {{"type", "obj"}, {"file", "inf.obj"}, {"material", "w"}}, point)
                .find("line 2: '1e400' is not a finite number"),
            std::string::npos);
  // A far vertex (its transform included), and a device instead of a file (read without end).
  std::ofstream(tempDir() / "far.obj") << "v 0 0 1\nv 2e7 0 1\nv 0 1 1\nf 1 2 3\n";
  EXPECT_NE(scene(cam, {{"type", "obj"}, {"file", "far.obj"}, {"material", "w"}}, point)
                .find("far.obj: a vertex at (20000000, 0, 1)"),
            std::string::npos);
  EXPECT_NE(scene(cam, {{"type", "obj"}, {"file", "/dev/zero"}, {"material", "w"}}, point)
                .find("/dev/zero is not a regular file"),
            std::string::npos);
}

TEST(Scene, StandardCornellBoxObjLoads) {
  // The classic Cornell box (millimetres) scaled to metres; its 18 quads become 36 triangles.
  const fs::path obj = fs::path(LUXFIELD_TEST_DATA) / "obj" / "cornell_box.obj";
  auto scene = sceneFrom(
      {{"camera",
        {{"eye", {0.278, 0.273, -0.8}},
         {"target", {0.278, 0.273, 0}},
         {"fov", 39},
         {"resolution", {32, 32}}}},
       {"shapes", {{{"type", "obj"}, {"file", obj.string()}, {"transform", {{"scale", 0.001}}}}}},
       {"lights",
        {{{"type", "area"},
          {"corner", {0.343, 0.5479, 0.227}},
          {"edge1", {0, 0, 0.105}},
          {"edge2", {-0.13, 0, 0}},
          {"radiance", 10}}}}});
  EXPECT_EQ(scene->primitiveCount(), 36u + 2u);  // + the area light's quad
  // The red wall is at x = 0.55 m, the green one at x = 0.
  SurfaceHit h;
  double t = 0;
  ASSERT_TRUE(scene->intersect({{0.278, 0.27, 0.15}, {1, 0, 0}, 0, 10}, h, t));
  EXPECT_NEAR(h.material->albedo({0, 0}).r, 0.63, 1e-6);
  ASSERT_TRUE(scene->intersect({{0.278, 0.27, 0.15}, {-1, 0, 0}, 0, 10}, h, t));
  EXPECT_NEAR(h.material->albedo({0, 0}).g, 0.45, 1e-6);
  const Image img = renderPath(*scene, {.spp = 4, .seed = 1});
  double sum = 0;
  for (float v : img.data()) sum += v;
  EXPECT_GT(sum, 0);
}

TEST(Scene, ThinLensRaysMeetAtTheFocusDistanceAndTexturesAreSampled) {
  Camera cam;
  cam.type = Camera::Type::ThinLens;
  cam.toWorld = Transform::lookAt({0, 0, 0}, {0, 0, 1}, {0, 1, 0});
  cam.apertureRadius = 0.05;
  cam.focusDistance = 2;
  cam.resX = cam.resY = 100;
  Rng rng(1);
  for (int i = 0; i < 20; ++i) {
    const double px = 100 * rng.uniform(), py = 100 * rng.uniform();
    Vec3 meet;
    for (int s = 0; s < 8; ++s) {
      const Ray r = cam.generate(px, py, {rng.uniform(), rng.uniform()});
      const Vec3 at = r.o + r.d * ((2 - r.o.z) / r.d.z);  // the plane z = focus
      if (s == 0) meet = at;
      ASSERT_NEAR(length(at - meet), 0, 1e-9);
    }
  }
  // A 2 x 1 texture, left black, right white, on a quad: v up, u right.
  Image tex(2, 1, 3);
  for (int c = 0; c < 3; ++c) tex.at(1, 0, c) = 1;
  writeImage(tempDir() / "tex.exr", tex);
  auto scene = sceneFrom(
      {{"camera", {{"eye", {0.5, 0.5, 1}}, {"target", {0.5, 0.5, 0}}}},
       {"materials", {{"t", {{"type", "diffuse"}, {"albedo", 1}, {"texture", "tex.exr"}}}}},
       {"shapes",
        {{{"type", "quad"},
          {"corner", {0, 0, 0}},
          {"edge1", {1, 0, 0}},
          {"edge2", {0, 1, 0}},
          {"material", "t"}}}},
       {"lights", {{{"type", "point"}, {"position", {0.5, 0.5, 1}}, {"intensity", 1}}}}});
  SurfaceHit h;
  double t = 0;
  ASSERT_TRUE(
      scene->intersect({{0.25, 0.5, 1}, {0, 0, -1}, 0, 10}, h, t));  // the black texel centre
  EXPECT_LT(h.material->albedo(h.uv).r, 0.1);
  ASSERT_TRUE(scene->intersect({{0.75, 0.5, 1}, {0, 0, -1}, 0, 10}, h, t));  // the white one
  EXPECT_GT(h.material->albedo(h.uv).r, 0.9);
}

TEST(Scene, BuiltInArchitectureHasAbout15000Primitives) {
  const TriangleMesh crypt = makeCrypt(4, 4, 3, 3, 24), cloister = makeCloister(20, 7, 4, 18);
  EXPECT_GT(crypt.indices.size() / 3, 12000u);
  EXPECT_LT(crypt.indices.size() / 3, 20000u);
  EXPECT_GT(cloister.indices.size() / 3, 12000u);
  EXPECT_LT(cloister.indices.size() / 3, 20000u);
}

TEST(Scene, PartialVertexAttributesAreDroppedAtBuild) {
  // A quad (with texture coordinates) followed by a bare triangle: the mesh has fewer uvs than
  // vertices. Reading them would run off the array (ASan caught it on the crypt); build() drops
  // them, and a hit reports barycentric coordinates instead.
  Scene scene;
  TriangleMesh m;
  appendQuad(m, {0, 0, 1}, {1, 0, 0}, {0, 1, 0});
  const auto base = static_cast<uint32_t>(m.positions.size());
  m.positions.insert(m.positions.end(), {{2, 0, 1}, {3, 0, 1}, {2, 1, 1}});
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
  ASSERT_EQ(m.uvs.size(), 4u);
  scene.meshes.push_back(m);
  scene.build();
  EXPECT_TRUE(scene.meshes[0].uvs.empty());
  SurfaceHit h;
  double t = 0;
  ASSERT_TRUE(scene.intersect({{2.2, 0.2, 0}, {0, 0, 1}, 0, 10}, h, t));
  EXPECT_NEAR(h.uv.x + h.uv.y, 0.4, 1e-6);
  // An index beyond the vertices is an error, not a crash.
  Scene bad;
  TriangleMesh b = m;
  b.indices.push_back(99);
  b.indices.push_back(0);
  b.indices.push_back(1);
  bad.meshes.push_back(b);
  EXPECT_THROW(bad.build(), Error);
}

TEST(Scene, LengthsTakeTheirUnitOrAreMetres) {
  const json mats = {{"m", {{"type", "diffuse"}}}};
  auto withUnits = sceneFrom(
      {{"camera",
        {{"eye", {0, 0, 0}}, {"target", {0, 0, 1}}, {"focus", "75cm"}, {"aperture", "5mm"}}},
       {"materials", mats},
       {"shapes",
        {{{"type", "sphere"}, {"centre", {0, 0, 2}}, {"radius", "25cm"}, {"material", "m"}}}}});
  auto inMetres = sceneFrom(
      {{"camera",
        {{"eye", {0, 0, 0}}, {"target", {0, 0, 1}}, {"focus", 0.75}, {"aperture", 0.005}}},
       {"materials", mats},
       {"shapes",
        {{{"type", "sphere"}, {"centre", {0, 0, 2}}, {"radius", 0.25}, {"material", "m"}}}}});
  EXPECT_DOUBLE_EQ(withUnits->spheres.at(0).radius, 0.25);
  EXPECT_DOUBLE_EQ(withUnits->spheres.at(0).radius, inMetres->spheres.at(0).radius);
  EXPECT_DOUBLE_EQ(withUnits->camera.focusDistance, inMetres->camera.focusDistance);
  EXPECT_DOUBLE_EQ(withUnits->camera.apertureRadius, 0.005);
  EXPECT_NE(
      errorOf([&] {
        sceneFrom(
            {{"camera", {{"eye", {0, 0, 0}}, {"target", {0, 0, 1}}}},
             {"materials", mats},
             {"shapes",
              {{{"type", "sphere"}, {"centre", {0, 0, 2}}, {"radius", "25"}, {"material", "m"}}}}});
      }).find("test.json"),
      std::string::npos);
}

TEST(Scene, BadScenesGiveClearErrors) {
  const json cam = {{"eye", {0, 0, 0}}, {"target", {0, 0, 1}}};
  const json quad = {{"type", "quad"},
                     {"corner", {0, 0, 1}},
                     {"edge1", {1, 0, 0}},
                     {"edge2", {0, 1, 0}},
                     {"material", "m"}};
  const json mats = {{"m", {{"type", "diffuse"}}}};
  EXPECT_NE(errorOf([&] {
              loadScene(tempDir() / "missing.json");
            }).find("missing.json: scene file not found"),
            std::string::npos);
  std::ofstream(tempDir() / "broken.json") << "{ \"camera\": ";
  EXPECT_NE(
      errorOf([&] { loadScene(tempDir() / "broken.json"); }).find("broken.json: not valid JSON"),
      std::string::npos);
  EXPECT_NE(errorOf([&] {
              sceneFrom({{"camera", cam}, {"materials", mats}, {"shapes", {quad}}, {"colour", 1}});
            }).find("test.json: colour: unknown key"),
            std::string::npos);
  json badQuad = quad;
  badQuad["material"] = "gold";
  EXPECT_NE(errorOf([&] {
              sceneFrom({{"camera", cam}, {"materials", mats}, {"shapes", {badQuad}}});
            }).find("shapes[0].material: unknown material 'gold'"),
            std::string::npos);
  EXPECT_NE(
      errorOf([&] {
        sceneFrom(
            {{"camera", cam}, {"materials", {{"m", {{"type", "velvet"}}}}}, {"shapes", {quad}}});
      }).find("materials.m: unknown material type 'velvet'"),
      std::string::npos);
  EXPECT_NE(errorOf([&] {
              sceneFrom({{"camera", cam},
                         {"materials", mats},
                         {"shapes", {quad}},
                         {"lights", {{{"type", "laser"}}}}});
            }).find("lights[0]: unknown light type 'laser'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              sceneFrom({{"camera", cam},
                         {"materials", mats},
                         {"shapes", {quad}},
                         {"lights", {{{"type", "point"}, {"position", {0, 0}}, {"power", 1}}}}});
            }).find("lights[0].position: must be [x, y, z]"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              sceneFrom({{"camera", cam},
                         {"materials", mats},
                         {"shapes", {{{"type", "obj"}, {"file", "nope.obj"}}}}});
            }).find("shapes[0]: OBJ file"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              sceneFrom({{"camera", cam},
                         {"materials", mats},
                         {"shapes", {quad}},
                         {"lights", {{{"type", "lightfield"}, {"file", "none.lf.exr"}}}}});
            }).find("none.lf.exr"),
            std::string::npos);
}

TEST(PathTracer, DeterministicForASeedWhateverTheThreads) {
  auto scene = sceneFrom(
      screenScene(0.12, {{"type", "lightfield"}, {"file", beamFile().string()}}, 0.08, 16));
  setThreadCount(1);
  const Image a = renderPath(*scene, {.spp = 8, .seed = 11});
  setThreadCount(2);
  const Image b = renderPath(*scene, {.spp = 8, .seed = 11});
  setThreadCount(0);
  const Image c = renderPath(*scene, {.spp = 8, .seed = 12});
  EXPECT_EQ(a.data(), b.data());
  EXPECT_NE(a.data(), c.data());
}

}  // namespace
}  // namespace luxfield
