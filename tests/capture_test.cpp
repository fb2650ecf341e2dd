// Capture folders across the layers: the camera simulator (acquire) -> process round trip in
// both setups (against the direct simulation and the exact answer), and every malformed folder.
#include "luxfield/process/capture.h"
#include "luxfield/process/calibrate.h"
#include "luxfield/process/check.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "luxfield/acquire/acquire_testutil.h"
#include "luxfield/acquire/camerasim.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

using testing::relativeL2;
using testing::SpanLuminaire;

LightFieldGeometry smallGeometry(Setup setup) {
  return testing::smallGeometry(setup == Setup::A ? 0.03 : 0.06);
}

class Capture : public ::testing::Test {
 protected:
  void SetUp() override {
    root = fs::temp_directory_path() /
           ("luxfield_capture_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    fs::create_directories(root);
  }
  void TearDown() override { fs::remove_all(root); }
  fs::path root;
};

SimulationSpec spanSpec(Setup setup) {
  SimulationSpec s;
  s.setup = setup;
  s.geometry = smallGeometry(setup);
  s.maxSamplesPerPixel = 64;  // the camera photographs the same measurement the direct run makes
  return s;
}

SpanLuminaire spanLuminaire(Setup setup) {
  const LightFieldGeometry g = smallGeometry(setup);
  return SpanLuminaire(makeSpanLightField(g, {}, beamCoefficients(3e-3, 0.12, g.d)));
}

Image projectAt(const LightField& lf, double distance) {
  ProjectionSpec p;
  p.distance = distance;
  p.width = p.height = 0.04 * distance / 0.1;
  p.resX = p.resY = 48;
  return project(lf, p);
}

}  // namespace

// simulate -> write-capture -> process against the direct simulation and the exact answer.
TEST_F(Capture, EndToEndInBothSetupsMatchesTheDirectSimulationWithinTheCameraNoise) {
  struct Case {
    luxfield::Setup setup;
    std::string format;
    int camera;
    double tolerance;  // relative L2 of the views, from the camera's noise and resampling
  };
  // Measured: 1.7 % (A, 8 bit), 0.5 % (A, linear 16 bit), 2.3 % (B, 8 bit), 0.6 % (B, float).
  for (const Case& c : {Case{Setup::A, "png8", 20, 0.03}, Case{Setup::A, "tiff16", 40, 0.012},
                        Case{Setup::B, "png8", 240, 0.04}, Case{Setup::B, "exr", 240, 0.012}}) {
    SCOPED_TRACE(toString(c.setup) + " " + c.format);
    const SimulationSpec spec = spanSpec(c.setup);
    const SpanLuminaire lum = spanLuminaire(c.setup);
    CameraSimSpec cam;
    cam.width = cam.height = c.camera;
    cam.format = c.format;
    cam.oversample = 1;  // the same measurement as the direct simulation's (same seed)
    const fs::path dir = root / (toString(c.setup) + c.format);
    CameraSimReport cr;
    const CaptureSpec capture = writeSimulatedCapture(lum, spec, cam, dir, &cr);
    EXPECT_EQ(cr.images, 5 * 5 * 2 * 3);
    ProcessReport rep;
    const LightField processed = processCapture(capture, {}, &rep);
    EXPECT_EQ(rep.images, cr.images);
    EXPECT_EQ(processed.info().unit, "W/m^2");
    const LightField direct = simulate(lum, spec);
    const double views = relativeL2(processed.viewData(), direct.viewData());
    EXPECT_LT(views, c.tolerance);
    // Flux (Eq. 10) within 1 % for linear images, 2 % through a recovered response (its
    // curve is good to about 1 % between codes 24 and 240).
    EXPECT_NEAR(processed.totalFlux()[1] / direct.totalFlux()[1], 1,
                c.format == "png8" ? 0.02 : 0.01);
    // The projections at the sensor distance and four times it, against the exact answer (the
    // light field itself): within the camera tolerance on top of the direct simulation's error.
    for (double z :
         {spec.geometry.zS + spec.geometry.d, 4 * (spec.geometry.zS + spec.geometry.d)}) {
      const Image truth = projectAt(lum.lightField(), z);
      const double ep = relativeL2(projectAt(processed, z).data(), truth.data());
      const double ed = relativeL2(projectAt(direct, z).data(), truth.data());
      EXPECT_LT(ep, ed + c.tolerance) << "z " << z;
    }
    if (c.setup == Setup::B) {
      EXPECT_LT(rep.homographyRmsPixels, 1e-3);
    }
  }
}

TEST_F(Capture, RobertsonAndTheMedianFilterAlsoWork) {
  const SimulationSpec spec = spanSpec(Setup::A);
  const SpanLuminaire lum = spanLuminaire(Setup::A);
  CameraSimSpec cam;
  cam.width = cam.height = 20;
  cam.oversample = 1;
  const CaptureSpec capture = writeSimulatedCapture(lum, spec, cam, root / "a");
  const LightField direct = simulate(lum, spec);
  const LightField robertson = processCapture(capture, {.response = ResponseMethod::Robertson});
  // Robertson has no smoothness term of its own, and with a constant exposure ratio (as every
  // camera's auto-bracketing has) its fixed point wanders along the ratio's periodic ambiguity:
  // about +-6 % in the curve, 8 % in the views here, against Debevec-Malik's 1.7 %.
  EXPECT_LT(relativeL2(robertson.viewData(), direct.viewData()), 0.11);
  // A 5 x 5 median on 20 x 20 pixel images blurs the beam: worse, but the same light field.
  const LightField median = processCapture(capture, {.median5x5 = true});
  EXPECT_LT(relativeL2(median.viewData(), direct.viewData()), 0.25);
  EXPECT_THROW(processCapture(capture, {.response = ResponseMethod::Linear}), Error);
}

TEST_F(Capture, AnotherOutputResolutionKeepsTheFluxAndTheGeometry) {
  const SimulationSpec spec = spanSpec(Setup::A);
  const SpanLuminaire lum = spanLuminaire(Setup::A);
  CameraSimSpec cam;
  cam.width = cam.height = 20;
  cam.oversample = 1;
  cam.format = "tiff16";
  const CaptureSpec capture = writeSimulatedCapture(lum, spec, cam, root / "a");
  const LightField full = processCapture(capture, {});
  ProcessOptions half;
  half.resolution = std::pair{10, 10};
  const LightField coarse = processCapture(capture, half);
  EXPECT_EQ(coarse.geometry().W, 10);
  EXPECT_EQ(coarse.geometry().sw, 2);  // the window still moves by whole pixels
  EXPECT_NEAR(coarse.geometry().ds, 2 * full.geometry().ds, 1e-15);
  EXPECT_NEAR(coarse.totalFlux()[1] / full.totalFlux()[1], 1, 1e-4);
  half.resolution = std::pair{14, 14};  // 0.714 mm pixels against a 2 mm grid step: 2.8 pixels
  EXPECT_THROW(processCapture(capture, half), Error);
}

TEST_F(Capture, EveryMalformedFolderNamesTheFile) {
  const SimulationSpec spec = spanSpec(Setup::A);
  const SpanLuminaire lum = spanLuminaire(Setup::A);
  CameraSimSpec cam;
  cam.width = cam.height = 20;
  cam.oversample = 1;
  cam.exposures = 2;
  const fs::path good = root / "good";
  writeSimulatedCapture(lum, spec, cam, good);
  // Nothing is overwritten: a second capture into the same folder fails.
  EXPECT_THROW(writeSimulatedCapture(lum, spec, cam, good), Error);
  const nlohmann::json original = nlohmann::json::parse(readTextFile(good / "capture.json"));
  const std::string firstImage = original["images"][0]["exposures"][0]["file"];

  struct Case {
    std::string name, expect;  // expect: a piece of the message (the file, the key)
    std::function<void(const fs::path&, nlohmann::json&)> mutate;
  };
  const std::vector<Case> cases = {
      {"missing image", firstImage,
       [&](const fs::path& d, nlohmann::json&) { fs::remove(d / firstImage); }},
      {"unreadable image", firstImage,
       [&](const fs::path& d, nlohmann::json&) { std::ofstream(d / firstImage) << "garbage"; }},
      {"wrong size", firstImage,
       [&](const fs::path& d, nlohmann::json&) { writePng(d / firstImage, Image(7, 5, 3, 0.5f)); }},
      {"16-bit for a recovered response", firstImage,
       [&](const fs::path& d, nlohmann::json&) {
         writePng(d / firstImage, Image(20, 20, 3, 0.5f), {.bitDepth = 16});
       }},
      {"exposure time missing", "images[0].exposures[0].time",
       [](const fs::path&, nlohmann::json& j) { j["images"][0]["exposures"][0].erase("time"); }},
      {"negative time", "images[0].exposures[0].time",
       [](const fs::path&, nlohmann::json& j) { j["images"][0]["exposures"][0]["time"] = -1; }},
      {"view missing", "has no negative slide",
       [](const fs::path&, nlohmann::json& j) { j["images"].erase(1); }},
      {"duplicate slide", "second",
       [](const fs::path&, nlohmann::json& j) { j["images"][1]["slide"] = "positive"; }},
      {"view outside the grid", "images[0].view[0]",
       [](const fs::path&, nlohmann::json& j) {
         j["images"][0]["view"] = {7, 0};
       }},
      {"grid too small", "images[",
       [](const fs::path&, nlohmann::json& j) {
         j["geometry"]["views"] = {3, 3};
       }},
      {"one exposure for debevec", "images[0].exposures",
       [](const fs::path&, nlohmann::json& j) { j["images"][0]["exposures"].erase(1); }},
      {"no dark frame", "no dark frame",
       [](const fs::path&, nlohmann::json& j) { j["darkFrames"].erase(0); }},
      {"unknown key", "geometry.colour",
       [](const fs::path&, nlohmann::json& j) { j["geometry"]["colour"] = 1; }},
      {"length without unit", "geometry.gap",
       [](const fs::path&, nlohmann::json& j) { j["geometry"]["gap"] = "20"; }},
      {"bad setup", "setup", [](const fs::path&, nlohmann::json& j) { j["setup"] = "C"; }},
      {"no slides", "slides", [](const fs::path&, nlohmann::json& j) { j.erase("slides"); }},
      {"bad response", "camera.response",
       [](const fs::path&, nlohmann::json& j) { j["camera"]["response"] = "magic"; }},
      {"B without intrinsics", "camera.intrinsics",
       [](const fs::path&, nlohmann::json& j) {
         j["setup"] = "B";
         j["screen"] = {{"albedo", 0.8}};
       }},
      {"non-integer window shift", "not an integer",
       [](const fs::path&, nlohmann::json& j) {
         j["geometry"]["resolution"] = {21, 20};
       }},
      {"window larger than the screen", "does not fit",
       [](const fs::path&, nlohmann::json& j) {
         j["setup"] = "B";
         j["camera"]["intrinsics"] = {{"focalLength", 100}, {"principalPoint", {10, 10}}};
         j["camera"]["screenCorners"] = {{0, 20}, {20, 20}, {20, 0}, {0, 0}};
         j["screen"] = {{"albedo", 0.8}, {"size", {"5mm", "5mm"}}};
       }},
      {"invalid JSON", "capture.json",
       [](const fs::path& d, nlohmann::json&) { std::ofstream(d / "capture.json") << "{ nope"; }},
      {"an absurd distance", "geometry.distance",
       [](const fs::path&, nlohmann::json& j) { j["geometry"]["distance"] = "1e7m"; }},
      {"an absurd gap", "geometry.gap",
       [](const fs::path&, nlohmann::json& j) { j["geometry"]["gap"] = "1e9m"; }},
      {"responseCurve is the capture.json", "camera.responseCurve",
       [](const fs::path&, nlohmann::json& j) { j["camera"]["responseCurve"] = "capture.json"; }},
      {"responseCurve that does not rise", "camera.responseCurve",
       [](const fs::path& d, nlohmann::json& j) {
         nlohmann::json curve = {{"format", "luxfield-response"},
                                 {"version", 1},
                                 {"method", "debevec"},
                                 {"levels", 256}};
         curve["linear"] = nlohmann::json::array();
         for (int z = 0; z < 256; ++z) curve["linear"].push_back({1.0, 1.0, 1.0});
         std::ofstream(d / "flat.json") << curve.dump();
         j["camera"]["responseCurve"] = "flat.json";
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = root / "bad";
    fs::remove_all(dir);
    fs::copy(good, dir, fs::copy_options::recursive);
    nlohmann::json j = original;
    c.mutate(dir, j);
    if (j != original) writeTextFileAtomic(dir / "capture.json", j.dump(1));
    // `check` reports whatever `process` refuses.
    EXPECT_FALSE(checkCapture(dir).ok()) << "check passed what process refuses";
    try {
      processCapture(readCapture(dir), {});
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
      // The file and key once ("capture.json: geometry.gap: capture.json: geometry.gap: ...").
      const size_t first = msg.find("capture.json:");
      EXPECT_TRUE(first == std::string::npos ||
                  msg.find("capture.json:", first + 1) == std::string::npos)
          << msg;
      EXPECT_NE(msg.find(c.name == "wrong size" || c.name.find("image") != std::string::npos ||
                                 c.name.find("16") != std::string::npos
                             ? firstImage.substr(6)
                             : std::string("capture.json")),
                std::string::npos)
          << msg;
    }
  }
  EXPECT_THROW(readCapture(root / "nothing-here"), Error);
}

// Setup B's refusals of `process` are `check`'s errors too (process/capture.h preflightCapture):
// reference points that are collinear or repeated, a window outside the camera image, a camera
// model that puts it there.
TEST_F(Capture, CheckReportsWhatProcessRefusesInSetupB) {
  const SimulationSpec spec = spanSpec(Setup::B);
  const SpanLuminaire lum = spanLuminaire(Setup::B);
  CameraSimSpec cam;
  cam.width = cam.height = 120;
  cam.oversample = 1;
  cam.exposures = 2;
  const fs::path good = root / "good";
  writeSimulatedCapture(lum, spec, cam, good);
  ASSERT_TRUE(checkCapture(good, {.pixels = false}).ok());
  const nlohmann::json original = nlohmann::json::parse(readTextFile(good / "capture.json"));
  auto corners = [](nlohmann::json& j, nlohmann::json points) {
    j["camera"].erase("referencePoints");
    j["camera"]["screenCorners"] = std::move(points);
  };
  struct Case {
    std::string name, expect;
    std::function<void(nlohmann::json&)> mutate;
  };
  const std::vector<Case> cases = {
      {"collinear corners", "camera.screenCorners",
       [&](nlohmann::json& j) {
         corners(j, {{10, 10}, {50, 50}, {90, 90}, {110, 110}});
       }},
      {"a repeated corner", "camera.screenCorners",
       [&](nlohmann::json& j) {
         corners(j, {{10, 110}, {10, 110}, {110, 10}, {10, 10}});
       }},
      {"collinear reference points", "camera.referencePoints",
       [](nlohmann::json& j) {
         j["camera"].erase("screenCorners");
         j["camera"]["referencePoints"] = nlohmann::json::array();
         for (int i = 0; i < 5; ++i)
           j["camera"]["referencePoints"].push_back(
               {{"image", {10 + 20 * i, 10 + 20 * i}},
                {"screen", {fmt::format("{}mm", 2 * i), fmt::format("{}mm", 2 * i)}}});
       }},
      {"the window beyond the image", "outside the",
       [&](nlohmann::json& j) {
         corners(j, {{-400, 520}, {520, 520}, {520, -400}, {-400, -400}});
       }},
      {"a distortion that folds the image", "distortion",
       [](nlohmann::json& j) { j["camera"]["intrinsics"]["k1"] = -1e5; }},
      {"a distortion that folds outside the points", "camera.intrinsics",
       [](nlohmann::json& j) {
         // The model r (1 + k1 r^2) folds at r = 1 / sqrt(-3 k1), whose image is 2/3 of that: put
         // it between the farthest reference point (0.08820 focal lengths from the principal point)
         // and the image's corner (0.08891).
         const double fold = 1.5 * 0.08855;
         j["camera"]["intrinsics"]["k1"] = -1 / (3 * fold * fold);
         j["camera"]["intrinsics"]["k2"] = 0;
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = root / "bad";
    fs::remove_all(dir);
    fs::copy(good, dir, fs::copy_options::recursive);
    nlohmann::json j = original;
    c.mutate(j);
    writeTextFileAtomic(dir / "capture.json", j.dump(1));
    std::string refused;
    try {
      processCapture(readCapture(dir), {});
    } catch (const Error& e) {
      refused = e.what();
    }
    EXPECT_NE(refused.find(c.expect), std::string::npos)
        << (refused.empty() ? "process accepted" : refused);
    const CaptureCheck r = checkCapture(dir, {.pixels = false});
    ASSERT_FALSE(r.ok()) << "check passed what process refuses: " << refused;
    EXPECT_NE(r.errors.front().line().find(c.expect), std::string::npos) << r.errors.front().line();
  }
}

// `luxfield check` (process/check.h) passes a good capture and finds what processing
// would get wrong or refuse: every malformed folder above as an error (never an exception), and
// what readCapture accepts but a lab gets wrong.
TEST_F(Capture, CheckPassesAGoodFolderAndFindsWhatIsWrong) {
  const SimulationSpec spec = spanSpec(Setup::A);
  const SpanLuminaire lum = spanLuminaire(Setup::A);
  CameraSimSpec cam;
  cam.width = cam.height = 20;
  cam.oversample = 1;
  cam.exposures = 3;
  const fs::path good = root / "good";
  writeSimulatedCapture(lum, spec, cam, good);
  const CaptureCheck ok = checkCapture(good);
  for (const CheckFinding& f : ok.errors) ADD_FAILURE() << f.line();
  for (const CheckFinding& f : ok.warnings) ADD_FAILURE() << "warning: " << f.line();
  ASSERT_TRUE(ok.spec);
  EXPECT_EQ(ok.shots.size(), ok.spec->shots.size());
  EXPECT_EQ(ok.cameraWidth, 20);
  EXPECT_EQ(ok.bitDepth, 8);
  EXPECT_NEAR(ok.expectedScalePositive, ok.spec->scalePositive, 1e-6 * ok.spec->scalePositive);
  EXPECT_NEAR(ok.expectedScaleNegative, ok.spec->scaleNegative, 1e-6 * ok.spec->scaleNegative);
  for (const ShotCheck& s : ok.shots) {
    EXPECT_GT(s.coverage, 0.5);
    EXPECT_NEAR(s.smallestRatio, 4, 1e-9);  // the simulator's 2-stop brackets
  }
  EXPECT_GT(ok.estimatedSeconds, 0);
  EXPECT_GT(ok.contactSheet.width(), 0);
  const nlohmann::json original = nlohmann::json::parse(readTextFile(good / "capture.json"));
  struct Case {
    std::string name, expect;
    bool error;
    std::function<void(nlohmann::json&)> mutate;
  };
  const std::vector<Case> cases = {
      {"another print's scale factors", "does not belong to", true,
       [](nlohmann::json& j) {
         j["slides"]["scalePositive"] = 1.6507;
         j["slides"]["scaleNegative"] = 0.6507;
       }},
      {"another print resolution", "slides.scale", true,
       [](nlohmann::json& j) { j["slides"]["dpi"] = 30; }},
      {"scale factors rounded", "slides.scalePositive", false,
       [](nlohmann::json& j) {
         j["slides"]["scalePositive"] = j["slides"]["scalePositive"].get<double>() * 1.004;
       }},
      {"the same exposure twice", "the same exposure twice", true,
       [](nlohmann::json& j) {
         j["images"][0]["exposures"][1]["time"] = j["images"][0]["exposures"][0]["time"];
       }},
      {"one image for two exposures", "used twice", true,
       [](nlohmann::json& j) {
         j["images"][1]["exposures"][0]["file"] = j["images"][0]["exposures"][0]["file"];
       }},
      {"a gap of 5 stops", "stops", false,
       [](nlohmann::json& j) {
         const double t = j["images"][0]["exposures"][2]["time"].get<double>();
         j["images"][0]["exposures"][2]["time"] = t * 8;  // 2 + 3 stops above the middle one
         j["darkFrames"].push_back({{"file", j["darkFrames"][0]["file"]}, {"time", t * 8}});
       }},
      {"unknown key (readCapture's errors)", "geometry.colour", true,
       [](nlohmann::json& j) { j["geometry"]["colour"] = 1; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = root / "bad";
    fs::remove_all(dir);
    fs::copy(good, dir, fs::copy_options::recursive);
    nlohmann::json j = original;
    c.mutate(j);
    writeTextFileAtomic(dir / "capture.json", j.dump(1));
    CaptureCheck r;
    ASSERT_NO_THROW(r = checkCapture(dir));
    const std::vector<CheckFinding>& found = c.error ? r.errors : r.warnings;
    ASSERT_FALSE(found.empty()) << (c.error ? "no error" : "no warning");
    EXPECT_NE(found.front().line().find(c.expect), std::string::npos) << found.front().line();
    EXPECT_EQ(r.ok(), !c.error);
  }
  // Nothing in the folder changed.
  EXPECT_EQ(nlohmann::json::parse(readTextFile(good / "capture.json")), original);
}

// An interrupted processing, resumed, gives the same light field file, byte for byte,
// as an uninterrupted one; a damaged or stale part is processed again.

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST_F(Capture, AnInterruptedProcessingResumedGivesTheSameBytes) {
  for (const luxfield::Setup setup : {luxfield::Setup::A, luxfield::Setup::B}) {
    SCOPED_TRACE(toString(setup));
    const SimulationSpec spec = spanSpec(setup);
    const SpanLuminaire lum = spanLuminaire(setup);
    CameraSimSpec cam;
    cam.width = cam.height = setup == luxfield::Setup::A ? 20 : 60;
    cam.oversample = 1;
    const fs::path dir = root / toString(setup);
    const CaptureSpec capture = writeSimulatedCapture(lum, spec, cam, dir / "capture");
    writeLightField(dir / "whole.lf.exr", processCapture(capture, {}));
    ProcessOptions o;
    o.workDir = dir / "work";
    o.stopAfter = static_cast<int>(capture.shots.size() / 2);  // as an interruption would
    EXPECT_THROW((void)processCapture(capture, o), Interrupted);
    o.stopAfter = 0;
    size_t parts = 0;
    for (const auto& e : fs::directory_iterator(*o.workDir))
      parts += e.path().extension() == ".part";
    EXPECT_GE(parts, capture.shots.size() / 2);
    ASSERT_LT(parts, capture.shots.size());
    // One part damaged: its checksum fails and it is processed again.
    const fs::path first = fs::directory_iterator(*o.workDir)->path();
    {
      std::string b = fileBytes(first);
      b[b.size() / 2] ^= 1;
      std::ofstream(first, std::ios::binary | std::ios::trunc) << b;
    }
    o.resume = true;
    ProcessReport rep;
    writeLightField(dir / "resumed.lf.exr", processCapture(capture, o, &rep));
    EXPECT_EQ(rep.resumed, static_cast<int>(parts) - 1);
    EXPECT_TRUE(fileBytes(dir / "whole.lf.exr") == fileBytes(dir / "resumed.lf.exr"));
    // Another option changes every part's key: nothing is reused.
    ProcessOptions median = o;
    median.median5x5 = true;
    ProcessReport rm;
    (void)processCapture(capture, median, &rm);
    EXPECT_EQ(rm.resumed, 0);
  }
}

// camera.blackLevel: a camera whose codes of no light are not 0. Without dark frames the black
// level is all that removes the pedestal; with them, it anchors the recovered curve (v = 0 at
// the black level, 1 at code 128), the unit the gain refers to.
TEST_F(Capture, ABlackLevelCaptureWithAKnownGainComesBackWithinOnePercentFlux) {
  struct Case {
    luxfield::Setup setup;
    std::string format;
    double black;
    bool noise;
    int camera;
  };
  for (const Case& c :
       {Case{Setup::A, "tiff16", 2048, false, 40}, Case{Setup::A, "png8", 16, true, 40},
        Case{Setup::B, "png8", 16, true, 240}, Case{Setup::B, "exr", 0.05, false, 240}}) {
    SCOPED_TRACE(toString(c.setup) + " " + c.format);
    const SimulationSpec spec = spanSpec(c.setup);
    const SpanLuminaire lum = spanLuminaire(c.setup);
    CameraSimSpec cam;
    cam.width = cam.height = c.camera;
    cam.format = c.format;
    cam.oversample = 1;
    cam.noise = c.noise;
    cam.blackLevel = c.black;
    const fs::path dir = root / (toString(c.setup) + c.format);
    const CaptureSpec capture = writeSimulatedCapture(lum, spec, cam, dir);
    EXPECT_EQ(capture.blackLevel, c.black);
    EXPECT_EQ(capture.darks.empty(), !c.noise);
    const LightField direct = simulate(lum, spec);
    ProcessReport rep;
    const LightField processed = processCapture(capture, {}, &rep);
    EXPECT_NEAR(processed.totalFlux()[1] / direct.totalFlux()[1], 1, 0.01);
    EXPECT_LT(relativeL2(processed.viewData(), direct.viewData()),
              c.format == "png8" ? 0.04 : 0.012);
    // The same images read as if the camera had no black level: the pedestal stays in.
    if (!c.noise) {
      CaptureSpec without = capture;
      without.blackLevel = 0;
      EXPECT_GT(std::abs(processCapture(without, {}).totalFlux()[1] / direct.totalFlux()[1] - 1),
                0.05);
    }
  }
  // Measured: flux +0.0 % (A, 16 bit, no dark frames), +0.55 % (A, 8 bit), -0.07 % (B, 8 bit),
  // -0.04 % (B, float, no dark frames); without the black level subtracted 4-30 % off.
  // Bad black levels name the key.
  const fs::path dir = root / "Apng8";
  nlohmann::json j = nlohmann::json::parse(fileBytes(dir / "capture.json"));
  EXPECT_TRUE(checkCapture(dir).warnings.empty());
  // check sees the pedestal in the dark frames when capture.json does not declare it.
  j["camera"].erase("blackLevel");
  writeTextFileAtomic(dir / "capture.json", j.dump());
  const CaptureCheck undeclared = checkCapture(dir);
  ASSERT_EQ(undeclared.warnings.size(), 1u);
  EXPECT_NE(undeclared.warnings[0].what.find("camera.blackLevel"), std::string::npos)
      << undeclared.warnings[0].what;
  EXPECT_NEAR(undeclared.darkMedianCode, 16, 2);
  for (const double bad : {-1.0, 200.0}) {
    j["camera"]["blackLevel"] = bad;
    writeTextFileAtomic(dir / "capture.json", j.dump());
    try {
      (void)readCapture(dir);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("camera.blackLevel"), std::string::npos) << e.what();
    }
  }
}

// luxfield calibrate: the gain from photographs of a reference of known irradiance (A) or of the
// screen under a known irradiance (B), with the response recovered jointly, against the camera
// simulator's true gain; the calibrated capture then comes back within 1 % flux.
TEST_F(Capture, CalibrateFindsTheTrueGainFromAReference) {
  for (const luxfield::Setup setup : {luxfield::Setup::A, luxfield::Setup::B}) {
    SCOPED_TRACE(toString(setup));
    const SimulationSpec spec = spanSpec(setup);
    const SpanLuminaire lum = spanLuminaire(setup);
    CameraSimSpec cam;
    cam.width = cam.height = setup == Setup::A ? 40 : 240;
    cam.oversample = 1;
    cam.blackLevel = 12;
    const fs::path dir = root / toString(setup);
    cam.referenceDir = dir / "reference";
    const CaptureSpec original = writeSimulatedCapture(lum, spec, cam, dir / "capture");
    const double truth = original.raw["simulated"]["gain"].get<double>();
    // The lab's capture.json has no gain yet.
    nlohmann::json j = original.raw;
    j["camera"].erase("gain");
    writeTextFileAtomic(dir / "capture" / "capture.json", j.dump(1));
    const CaptureSpec capture = readCapture(dir / "capture");
    EXPECT_EQ(capture.gain, 0);
    const ReferenceSpec ref = readReference(cam.referenceDir, capture);
    const CalibrationResult r = calibrateCapture(capture, ref);
    // Measured: -0.18 % (A), -0.58 % (B); the calibrated flux +0.68 % (A), +0.57 % (B).
    EXPECT_NEAR(r.gain / truth, 1, 0.01);
    EXPECT_GT(r.pixels, 100u);
    const std::string before = fileBytes(dir / "capture" / "capture.json");
    writeCalibratedCapture(capture, ref, r, dir / "calibrated");
    EXPECT_EQ(fileBytes(dir / "capture" / "capture.json"),
              before);  // the capture folder is only read
    EXPECT_THROW(writeCalibratedCapture(capture, ref, r, dir / "calibrated"),
                 Error);  // not overwritten
    EXPECT_THROW(writeCalibratedCapture(capture, ref, r, dir / "capture"), Error);
    const CaptureSpec calibrated = readCapture(dir / "calibrated");
    EXPECT_EQ(calibrated.gain, r.gain);
    EXPECT_EQ(calibrated.responseCurve, fs::path("response.json"));
    ProcessReport rep;
    const LightField processed = processCapture(calibrated, {}, &rep);
    const LightField direct = simulate(lum, spec);
    EXPECT_NEAR(processed.totalFlux()[1] / direct.totalFlux()[1], 1, 0.01);
    EXPECT_EQ(processed.info().unit, "W/m^2");
  }
}

}  // namespace luxfield

namespace luxfield {

// calibrate reads its reference as check reads a capture: a bracket of one exposure given three
// times (the gain came out 75 % low), an irradiance of 1e-300 or 1e300 W/m^2 (inf or null in
// the written capture.json), dark frames brighter than the exposures (a negative gain) are
// refused naming reference.json and the key; a capture's camera.gain of 1e-300 too.
TEST_F(Capture, CalibrateRefusesAReferenceThatCannotGiveAGain) {
  const SimulationSpec spec = spanSpec(Setup::A);
  const SpanLuminaire lum = spanLuminaire(Setup::A);
  CameraSimSpec cam;
  cam.width = cam.height = 40;
  cam.oversample = 1;
  cam.blackLevel = 12;
  cam.referenceDir = root / "reference";
  writeSimulatedCapture(lum, spec, cam, root / "capture");
  nlohmann::json j = nlohmann::json::parse(readTextFile(root / "capture" / "capture.json"));
  j["camera"].erase("gain");
  writeTextFileAtomic(root / "capture" / "capture.json", j.dump(1));
  const CaptureSpec capture = readCapture(root / "capture");
  const nlohmann::json original =
      nlohmann::json::parse(readTextFile(cam.referenceDir / "reference.json"));
  ASSERT_TRUE(original.contains("darkFrames"));
  ASSERT_NO_THROW(calibrateCapture(capture, readReference(cam.referenceDir, capture)));
  struct Case {
    std::string name, expect;
    std::function<void(const fs::path&, nlohmann::json&)> mutate;
  };
  const std::vector<Case> cases = {
      {"one exposure three times", "exposures: the same exposure twice",
       [](const fs::path&, nlohmann::json& r) {
         for (auto& e : r["exposures"]) e["time"] = r["exposures"][0]["time"];
       }},
      {"an irradiance of 1e-300", "irradiance: must be between",
       [](const fs::path&, nlohmann::json& r) { r["irradiance"] = 1e-300; }},
      {"an irradiance of 1e300", "irradiance: must be between",
       [](const fs::path&, nlohmann::json& r) { r["irradiance"] = 1e300; }},
      {"dark frames brighter than the exposures", "dark frames",
       [](const fs::path& d, nlohmann::json& r) {
         for (const auto& f : r["darkFrames"])
           writePng(d / f["file"].get<std::string>(), Image(40, 40, 3, 0.9f));
       }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path dir = root / "bad";
    fs::remove_all(dir);
    fs::copy(cam.referenceDir, dir, fs::copy_options::recursive);
    nlohmann::json r = original;
    c.mutate(dir, r);
    writeTextFileAtomic(dir / "reference.json", r.dump(1));
    try {
      const CalibrationResult result = calibrateCapture(capture, readReference(dir, capture));
      ADD_FAILURE() << "accepted, gain " << result.gain;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
      EXPECT_NE(msg.find("reference.json"), std::string::npos) << msg;
    }
  }
  // A capture's gain whose quotient overflows.
  for (const double gain : {1e-300, 1e300}) {
    j["camera"]["gain"] = gain;
    writeTextFileAtomic(root / "capture" / "capture.json", j.dump(1));
    try {
      (void)readCapture(root / "capture");
      ADD_FAILURE() << "accepted camera.gain " << gain;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("camera.gain: must be between"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace luxfield
