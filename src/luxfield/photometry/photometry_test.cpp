#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "luxfield/lightfield/projection.h"
#include "luxfield/photometry/export.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/sampling/sampling_testutil.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / "luxfield_photometry_test";
  fs::create_directories(dir);
  return dir;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// ---- LM-63 ---------------------------------------------------------------------------------

TEST(Ies, RealFilesIntegrateToTheirPublishedLumens) {
  // Zonal lumens of five manufacturers' files as a commercial tool (Photometric Toolbox)
  // integrates them (tests/data/ies/README.md).
  const fs::path dir = fs::path(LUXFIELD_TEST_DATA) / "ies";
  const std::pair<const char*, double> files[] = {{"1.ies", 9217.18},
                                                  {"2.ies", 5834.2},
                                                  {"3.ies", 13359.57},
                                                  {"4.ies", 5821.76},
                                                  {"5.ies", 753.8}};
  for (const auto& [name, lumens] : files) {
    const IesProfile p = readIes(dir / name);
    EXPECT_EQ(p.photometricType, 1) << name;
    EXPECT_NEAR(p.totalFlux(), lumens, 1e-3 * lumens) << name;  // 3.ies: 0.08 % apart
  }
}

std::string makeIes(const std::string& version, const std::string& tilt, int type,
                    const std::vector<double>& v, const std::vector<double>& h,
                    const std::function<double(double, double)>& cd, double multiplier = 1) {
  std::string s = version.empty() ? "" : version + "\n";
  s += "[TEST] synthetic\n[MANUFAC] luxfield tests\n[MORE] second line\n" + tilt + "\n";
  s += fmt::format("1 -1 {} {} {} {} 2 0.1 0.1 0\n1 1 10\n", multiplier, v.size(), h.size(), type);
  for (double x : v) s += fmt::format("{} ", x);
  s += "\n";
  for (double x : h) s += fmt::format("{} ", x);
  s += "\n";
  for (double hh : h) {
    for (double vv : v) s += fmt::format("{:.9g}, ", cd(vv, hh));
    s += "\n";
  }
  return s;
}

std::vector<double> range(double a, double b, double step) {
  std::vector<double> r;
  for (double x = a; x <= b + 1e-9; x += step) r.push_back(x);
  return r;
}

TEST(Ies, AnalyticDistributionsInEveryVersionAndSymmetry) {
  constexpr double deg = kPi / 180;
  // Lambertian I0 cos(gamma) on the lower hemisphere: flux pi I0 (linear interpolation on a
  // 1 degree grid is exact to ~1e-4).
  const auto lambert = [](double g, double) {
    return g <= 90 ? 100 * std::cos(g * kPi / 180) : 0.0;
  };
  for (const std::string version :
       {"", "IESNA91", "IESNA:LM-63-1995", "IESNA:LM-63-2002", "IES:LM-63-2019"})
    for (double lastH : {0.0, 90.0, 180.0, 360.0}) {
      const std::vector<double> h = lastH == 0 ? std::vector<double>{0} : range(0, lastH, 15);
      const IesProfile p =
          parseIes(makeIes(version, "TILT=NONE", 1, range(0, 180, 1), h, lambert), "lambert.ies");
      EXPECT_NEAR(p.totalFlux(), kPi * 100, 1e-3 * kPi * 100) << version << " " << lastH;
      EXPECT_NEAR(p.intensity({std::sin(30 * deg), 0, std::cos(30 * deg)}),
                  100 * std::cos(30 * deg), 1e-6);
      EXPECT_NEAR(p.intensity({-0.3, -0.4, std::sqrt(0.75)}), 100 * std::sqrt(0.75), 5e-3);
      EXPECT_EQ(p.intensity({0, 0, -1}), 0);
      EXPECT_EQ(p.keyword("MANUFAC"), "luxfield tests\nsecond line");
    }
  // Bilateral about the C90-C270 plane: I depends on C; reading C in 90..270 and reflecting.
  const auto lobed = [](double g, double c) {
    return (g <= 90 ? 1.0 : 0.0) * (2 + std::sin(c * kPi / 180));
  };  // symmetric about C90-C270
  const IesProfile full = parseIes(
      makeIes("IES:LM-63-2019", "TILT=NONE", 1, range(0, 180, 5), range(0, 360, 5), lobed), "full");
  const IesProfile half = parseIes(
      makeIes("IES:LM-63-2019", "TILT=NONE", 1, range(0, 180, 5), range(90, 270, 5), lobed),
      "half");
  for (double c : {0.0, 20.0, 100.0, 200.0, 300.0}) {
    const Vec3 d(std::sin(40 * deg) * std::cos(c * deg), std::sin(40 * deg) * std::sin(c * deg),
                 std::cos(40 * deg));
    EXPECT_NEAR(half.intensity(d), full.intensity(d), 1e-9) << c;
  }
  EXPECT_NEAR(half.totalFlux(), full.totalFlux(), 1e-9 * full.totalFlux());
  // Type B: I = cos H cos V on the front hemisphere has flux integral cos H cos^2 V dV dH = pi.
  const auto typeB = [](double v, double h) {
    return std::cos(h * kPi / 180) * std::cos(v * kPi / 180);
  };
  for (double h0 : {-90.0, 0.0})
    for (double v0 : {-90.0, 0.0}) {
      const IesProfile b = parseIes(
          makeIes("IESNA:LM-63-2002", "TILT=NONE", 2, range(v0, 90, 1), range(h0, 90, 1), typeB),
          "b");
      EXPECT_NEAR(b.totalFlux(), kPi, 1e-3 * kPi);
      EXPECT_NEAR(b.intensity({std::sin(-30 * deg), 0, std::cos(30 * deg)}), std::cos(30 * deg),
                  1e-6);
      EXPECT_NEAR(b.intensity({0, std::sin(20 * deg), std::cos(20 * deg)}), std::cos(20 * deg),
                  1e-6);
    }
  // TILT=INCLUDE: the factor at 0 degrees scales everything; the multiplier too.
  const IesProfile tilted =
      parseIes(makeIes("IESNA:LM-63-1995", "TILT=INCLUDE\n1\n3\n0 45 90\n0.5 0.75 1.0", 1,
                       range(0, 180, 1), {0}, lambert, 2.0),
               "tilt");
  EXPECT_NEAR(tilted.totalFlux(), kPi * 100, 1e-3 * kPi * 100);
}

TEST(Ies, WriteReadRoundTrip) {
  const auto cd = [](double g, double c) {
    return g < 60 ? 1000 * (1 + 0.3 * std::sin(c * kPi / 90)) * std::cos(g * kPi / 120) : 0;
  };
  const IesProfile p = parseIes(
      makeIes("IES:LM-63-2019", "TILT=NONE", 1, range(0, 90, 2.5), range(0, 360, 10), cd), "x");
  const fs::path path = tempDir() / "roundtrip.ies";
  writeIes(path, p);
  const IesProfile q = readIes(path);
  EXPECT_EQ(q.version, "IES:LM-63-2019");
  ASSERT_EQ(q.candela.size(), p.candela.size());
  for (size_t i = 0; i < p.candela.size(); ++i)
    EXPECT_NEAR(q.candela[i], p.candela[i], 1e-6 * (1 + p.candela[i]));
  EXPECT_EQ(q.keyword("MANUFAC"), p.keyword("MANUFAC"));
  EXPECT_NEAR(q.totalFlux(), p.totalFlux(), 1e-6 * p.totalFlux());
}

TEST(Ies, BadFilesGiveClearErrors) {
  const std::string good =
      makeIes("IES:LM-63-2019", "TILT=NONE", 1, {0, 90}, {0}, [](double, double) { return 1.0; });
  EXPECT_NE(errorOf([&] {
              parseIes("IESNA:LM-63-2002\n[TEST] x\n1 2 3\n", "a.ies");
            }).find("a.ies: no TILT= line"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              parseIes(good.substr(0, good.size() - 4), "b.ies");
            }).find("b.ies: the file ends before the candela"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { parseIes(good + " 7\n", "c.ies"); }).find("c.ies: 1 numbers after"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              parseIes(
                  makeIes("", "TILT=lamp.tlt", 1, {0, 90}, {0}, [](double, double) { return 1.0; }),
                  "d.ies");
            }).find("external tilt file"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              parseIes(
                  makeIes("", "TILT=NONE", 1, {0, 90, 45}, {0}, [](double, double) { return 1.0; }),
                  "e.ies");
            }).find("vertical angles are not increasing"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              parseIes(
                  makeIes("", "TILT=NONE", 1, {0, 90}, {0, 45}, [](double, double) { return 1.0; }),
                  "f.ies");
            }).find("fit no LM-63 symmetry"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              parseIes(
                  makeIes("", "TILT=NONE", 3, {0, 90}, {0}, [](double, double) { return 1.0; }),
                  "g.ies");
            }).find("type A is not supported"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readIes(tempDir() / "missing.ies"); }).find("missing.ies"),
            std::string::npos);
}

// ---- TM-25 ---------------------------------------------------------------------------------

// With negative coefficients photons come from the clamped reconstruction, which holds more
// flux than Eq. 10 (about 10 % more for this light field); the ray file still carries Eq. 10.
TEST(Tm25, RaysOfALightFieldWithNegativeCoefficientsSumToItsEq10Flux) {
  const LightField lf = testing::testLightField(testing::Kind::Negative);
  const auto f = lf.totalFlux();
  const double eq10 = (f[0] + f[1] + f[2]) / 3;
  for (const CellSampling cell : {CellSampling::Exact, CellSampling::Uniform}) {
    const EmissionSampler s(lf, {Lookup::Alias, cell});
    ASSERT_GT(s.clampedFlux()[0], 1.01 * f[0]);
    const RaySet rays = emitRays(s, {.count = 20000, .seed = 5, .source = "negative"});
    EXPECT_NEAR(rays.totalFlux(), eq10, 1e-3 * eq10) << toString(cell);
    EXPECT_NEAR(rays.header.radiantFlux, eq10, 1e-3 * eq10);
  }
}

// A description holding what is not a Unicode scalar value (info --json failed with a
// JSON type error) is read as valid UTF-8 with U+FFFD in its place.
TEST(Tm25, InvalidUtf32InTheDescriptionIsReplaced) {
  const LightField lf = testing::testLightField(testing::Kind::Beam);
  const EmissionSampler s(lf);
  RaySet rays = emitRays(s, {.count = 10, .seed = 1, .source = "beam"});
  rays.header.description[0] = "ab";
  const fs::path path = tempDir() / "utf32.tm25";
  writeTm25(path, rays);
  for (const uint32_t bad : {0x00110000u, 0x0000d800u, 0xffffffffu}) {
    {
      std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(256 + 32 + 4);  // description 1, its second character
      f.write(reinterpret_cast<const char*>(&bad), 4);
    }
    const RaySet back = readTm25(path);
    EXPECT_EQ(back.header.description[0], "a\xef\xbf\xbd") << std::hex << bad;
    EXPECT_NO_THROW(nlohmann::json(back.header.description[0]).dump());
  }
}

// A light field with no emission is refused (it wrote zero-direction rays, exit 0).
TEST(Tm25, ALightFieldThatEmitsNothingHasNoRays) {
  const LightField beam = testing::testLightField(testing::Kind::Beam);
  const LightField dark(beam.geometry(), beam.info(),
                        std::vector<float>(beam.viewData().size(), 0.0f));
  const EmissionSampler s(dark);
  EXPECT_NE(errorOf([&] {
              emitRays(s, {.count = 10, .seed = 1, .source = "dark.lf.exr"});
            }).find("dark.lf.exr emits no light"),
            std::string::npos);
}

// A position of 3e38 mm is finite but no position (Embree asserted on it).
TEST(Tm25, HugePositionsAreRefused) {
  const LightField lf = testing::testLightField(testing::Kind::Beam);
  const EmissionSampler s(lf);
  RaySet rays = emitRays(s, {.count = 10, .seed = 1, .source = "beam"});
  const fs::path path = tempDir() / "huge.tm25";
  fs::remove(path);
  // The writer refuses what the reader would (luxfield writes no file it refuses to read).
  RaySet huge = rays;
  huge.data[7 * 3 + 1] = 3e38f;  // ray 3, y
  EXPECT_NE(errorOf([&] { writeTm25(path, huge); }).find("ray 3 has a position of"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(path));
  // And the reader refuses such a file made otherwise: the float patched in a written file.
  writeTm25(path, rays);
  std::string bytes = readTextFile(path);
  const float y = rays.data[7 * 3 + 1], big = 3e38f;
  const size_t at = bytes.find(std::string(reinterpret_cast<const char*>(&y), 4));
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at, 4, std::string(reinterpret_cast<const char*>(&big), 4));
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_NE(errorOf([&] { readTm25(path); }).find("has a position of"), std::string::npos);
}

TEST(Tm25, LightFieldRaysRoundTripAndSumToTheFlux) {
  const LightField lf = testing::testLightField(testing::Kind::Beam);
  const EmissionSampler s(lf, {Lookup::Alias, CellSampling::Exact});
  const RaySet rays = emitRays(s, {.count = 50000, .seed = 3, .source = "beam"});
  ASSERT_EQ(rays.size(), 50000u);
  EXPECT_NEAR(rays.totalFlux(), lf.totalFlux()[0],
              1e-5 * lf.totalFlux()[0]);  // equal-power photons: exact
  const fs::path path = tempDir() / "beam.tm25";
  writeTm25(path, rays);
  // Header + flags + description + text + rays.
  const size_t textBytes = (rays.header.additionalText.size() + 7) / 8 * 32;
  EXPECT_EQ(fs::file_size(path), 256 + 32 + 9 * 4000 + textBytes + 50000 * 7 * 4);
  const RaySet back = readTm25(path);
  EXPECT_EQ(back.header.rayCount, rays.header.rayCount);
  EXPECT_EQ(back.header.radiantFlux, rays.header.radiantFlux);
  EXPECT_EQ(back.header.description[3], rays.header.description[3]);
  EXPECT_EQ(back.header.additionalText, rays.header.additionalText);
  EXPECT_EQ(back.data, rays.data);
  const LightFieldGeometry& g = lf.geometry();
  for (size_t i = 0; i < back.size(); i += 997) {
    EXPECT_NEAR(back.position(i).z, g.zS, 1e-9);
    EXPECT_NEAR(length(back.direction(i)), 1, 1e-6);
  }
  // The same seed gives the same file content.
  const RaySet again = emitRays(s, {.count = 50000, .seed = 3, .source = "beam"});
  EXPECT_EQ(again.data, rays.data);
}

TEST(Tm25, MalformedFilesAreRejected) {
  const LightField lf = testing::testLightField(testing::Kind::Beam);
  const EmissionSampler s(lf);
  const fs::path good = tempDir() / "good.tm25";
  writeTm25(good, emitRays(s, {.count = 100, .seed = 1}));
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto variant = [&](const std::string& name, std::string content) {
    const fs::path p = tempDir() / name;
    std::ofstream(p, std::ios::binary) << content;
    return errorOf([&] { readTm25(p); });
  };
  std::string b = bytes;
  b[0] = 'X';
  EXPECT_NE(variant("magic.tm25", b).find("magic.tm25: not a TM-25"), std::string::npos);
  b = bytes;
  b[4] = 0x12;
  EXPECT_NE(variant("version.tm25", b).find("file version"), std::string::npos);
  EXPECT_NE(variant("short.tm25", bytes.substr(0, bytes.size() - 10)).find("ray data"),
            std::string::npos);
  EXPECT_NE(variant("long.tm25", bytes + "abcd").find("ray data"), std::string::npos);
  EXPECT_NE(variant("header.tm25", bytes.substr(0, 100)).find("header.tm25: truncated"),
            std::string::npos)
      << variant("header.tm25", bytes.substr(0, 100));
  b = bytes;
  b[256] = 0;  // position flag
  EXPECT_NE(variant("flag.tm25", b).find("position and direction flags"), std::string::npos);
}

// ---- the far field -------------------------------------------------------------------------

TEST(FarField, ZonalFluxIsTheLightFieldFluxAndTheAxisAgreesAt20Sizes) {
  const LightField lf = testing::testLightField(testing::Kind::Beam);
  const EmissionSampler s(lf);
  const IesProfile ies = farFieldIes(s, {.resolutionDeg = 2.5, .rays = 4000000});
  // Radiometric and grey: 683 lm per W.
  ASSERT_EQ(lf.info().unit, "W/m^2");
  EXPECT_NEAR(ies.totalFlux(), kPeakEfficacy * lf.totalFlux()[0],
              0.01 * kPeakEfficacy * lf.totalFlux()[0]);
  const IesProfile scaled =
      farFieldIes(s, {.resolutionDeg = 1, .rays = 2000000, .luminousFlux = 250});
  EXPECT_NEAR(scaled.totalFlux(), 250, 2.5);
  // On the axis of the beam, 20 luminaire sizes away from S.
  const LightFieldGeometry& g = lf.geometry();
  const double size = std::max(ies.length, ies.width);
  const double distance = g.zS + 20 * size;
  // The beam is tilted by (0.08, -0.05) rad: its axis crosses the plane here.
  const double x = std::tan(0.08) * 20 * size, y = std::tan(-0.05) * 20 * size;
  ProjectionSpec spec;
  spec.distance = distance;
  spec.width = spec.height = 0.004;
  spec.resX = spec.resY = 1;
  spec.centre = {x, y};
  const double near = project(lf, spec).at(0, 0, 0) * kPeakEfficacy;
  const double far = ies.irradiance(distance, x, y);
  EXPECT_NEAR(far, near, 0.02 * near);
  // Close to S the point-source model is far off: the near-field / far-field gap the paper is
  // about.
  spec.distance = g.zS + 1 * size;
  spec.centre = {std::tan(0.08) * size, std::tan(-0.05) * size};
  const double nearClose = project(lf, spec).at(0, 0, 0) * kPeakEfficacy;
  EXPECT_GT(std::abs(ies.irradiance(spec.distance, spec.centre.x, spec.centre.y) - nearClose),
            0.05 * nearClose);
}

TEST(FarField, BadOptionsAreErrors) {
  const LightField lf = testing::testLightField(testing::Kind::Beam);
  const EmissionSampler s(lf);
  EXPECT_NE(errorOf([&] { farFieldIes(s, {.resolutionDeg = 7}); }).find("must divide 90"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { farFieldIes(s, {.resolutionDeg = 1, .rays = 10}); }).find("too few"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { emitRays(s, {.count = 0}); }).find("count: must be at least 1"),
            std::string::npos);
}

}  // namespace
}  // namespace luxfield
