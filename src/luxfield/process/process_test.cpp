// process/'s own functions on capture folders written here by hand (no camera simulator: that is
// acquire/, beside this layer): calibrate's estimate, check's rules, the processing's linearity.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "luxfield/capture/format.h"
#include "luxfield/image/io.h"
#include "luxfield/process/calibrate.h"
#include "luxfield/process/capture.h"
#include "luxfield/process/check.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"

namespace luxfield {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 32;        // camera pixels
constexpr double kAperture = 8;  // f-number
constexpr double kIso = 100;

// Relative exposure, as CaptureExposure::relative() defines it (docs/CAPTURE.md).
double relativeExposure(double t) { return t * (kIso / 100) / (kAperture * kAperture); }

// A uniform linear EXR whose value is `perExposure` times the relative exposure of time t.
void writeUniform(const fs::path& file, double perExposure, double t) {
  fs::create_directories(file.parent_path());
  writeImage(file, Image(kSide, kSide, 3, static_cast<float>(perExposure * relativeExposure(t))));
}

// A setup-A capture of one view through the box prefilter: a linear camera (EXR), two exposures
// of `perExposure` (the camera's value per unit relative exposure) each; `times` the exposures'.
fs::path writeCapture(const fs::path& dir, double perExposure, std::vector<double> times,
                      double gain = 0) {
  fs::remove_all(dir);
  nlohmann::json exposures = nlohmann::json::array();
  for (size_t i = 0; i < times.size(); ++i) {
    const std::string file = "views/v_" + std::to_string(i) + ".exr";
    writeUniform(dir / file, perExposure, times[i]);
    exposures.push_back({{"file", file}, {"time", times[i]}});
  }
  nlohmann::json camera = {{"response", "linear"}, {"aperture", kAperture}, {"iso", kIso}};
  if (gain > 0) camera["gain"] = gain;
  const nlohmann::json j = {
      {"format", "luxfield-capture"},
      {"version", 1},
      {"setup", "A"},
      {"basis", "hat"},
      {"prefilter", "box"},
      {"geometry",
       {{"views", {1, 1}},
        {"spacing", "2mm"},
        {"gap", "20mm"},
        {"distance", "35mm"},
        {"window", {"16mm", "16mm"}},
        {"resolution", {8, 8}}}},
      {"camera", camera},
      {"darkFrames", nlohmann::json::array()},
      {"images", {{{"view", {0, 0}}, {"slide", "open"}, {"exposures", exposures}}}}};
  writeTextFileAtomic(dir / "capture.json", j.dump(1));
  return dir;
}

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("luxfield_process_test_" + name);
}

}  // namespace

// The gain is the merged value over the reference's irradiance: images of g E per unit exposure
// under an irradiance E give g, whatever the exposures, in every channel, with no spread.
TEST(Calibrate, TheGainIsTheMergedValueOverTheIrradiance) {
  const double g = 3.5, E = 2.0;
  const fs::path dir = writeCapture(scratch("cal"), 1.0, {1.0 / 8, 1.0 / 2});
  const fs::path ref = scratch("cal_ref");
  fs::remove_all(ref);
  nlohmann::json exposures = nlohmann::json::array();
  for (double t : {1.0 / 16, 1.0 / 4}) {
    const std::string file = "ref_" + std::to_string(static_cast<int>(1 / t)) + ".exr";
    writeUniform(ref / file, g * E, t);
    exposures.push_back({{"file", file}, {"time", t}});
  }
  writeTextFileAtomic(ref / "reference.json", nlohmann::json{{"format", "luxfield-reference"},
                                                             {"version", 1},
                                                             {"irradiance", E},
                                                             {"exposures", exposures}}
                                                  .dump(1));
  const CaptureSpec capture = readCapture(dir);
  const CalibrationResult r = calibrateCapture(capture, readReference(ref, capture));
  EXPECT_NEAR(r.gain, g, 1e-5 * g);
  for (double c : r.channelGain) EXPECT_NEAR(c, g, 1e-5 * g);
  EXPECT_LT(r.spread, 1e-6);
  EXPECT_GE(r.pixels, size_t{16});
  // An irradiance given per channel divides each channel's gain by its own.
  nlohmann::json j = parseJsonText(readTextFile(ref / "reference.json"), "reference.json");
  j["irradiance"] = {E, 2 * E, 4 * E};
  writeTextFileAtomic(ref / "reference.json", j.dump(1));
  const CalibrationResult rgb = calibrateCapture(capture, readReference(ref, capture));
  EXPECT_NEAR(rgb.channelGain[0], g, 1e-5 * g);
  EXPECT_NEAR(rgb.channelGain[1], g / 2, 1e-5 * g);
  EXPECT_NEAR(rgb.channelGain[2], g / 4, 1e-5 * g);
  fs::remove_all(dir);
  fs::remove_all(ref);
}

// check's rules on a folder: a good one passes; one exposure twice, or an image that is not
// there, is an error naming it.
TEST(Check, ABracketNeedsDistinctExposuresAndEveryImage) {
  const fs::path dir = writeCapture(scratch("check"), 1.0, {1.0 / 8, 1.0 / 2}, 1.0);
  EXPECT_TRUE(checkCapture(dir, {.pixels = true}).ok());
  writeCapture(dir, 1.0, {1.0 / 8, 1.0 / 8}, 1.0);
  const CaptureCheck twice = checkCapture(dir, {.pixels = false});
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.errors.front().line().find("the same exposure twice"), std::string::npos)
      << twice.errors.front().line();
  writeCapture(dir, 1.0, {1.0 / 8, 1.0 / 2}, 1.0);
  fs::remove(dir / "views" / "v_1.exr");
  const CaptureCheck missing = checkCapture(dir, {.pixels = false});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.errors.front().line().find("v_1.exr"), std::string::npos)
      << missing.errors.front().line();
  fs::remove_all(dir);
}

// Processing is linear in the light and divides by the gain: twice the light gives twice the
// light field, twice the gain half of it, and a uniform exposure gives a uniform view.
TEST(ProcessCapture, IsLinearInTheLightAndDividesByTheGain) {
  const auto field = [](double light, double gain) {
    const fs::path dir = writeCapture(scratch("linear"), light, {1.0 / 8, 1.0 / 2}, gain);
    const LightField lf = processCapture(readCapture(dir), ProcessOptions{});
    fs::remove_all(dir);
    return lf.viewData();
  };
  const std::vector<float> one = field(1.0, 1.0), two = field(2.0, 1.0), half = field(1.0, 2.0);
  ASSERT_EQ(one.size(), size_t{8 * 8 * 3});
  ASSERT_GT(one[0], 0.0f);
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_NEAR(one[i], one[0], 1e-5 * one[0]);
    EXPECT_NEAR(two[i], 2 * one[i], 1e-5 * one[i]);
    EXPECT_NEAR(half[i], 0.5 * one[i], 1e-5 * one[i]);
  }
}

}  // namespace luxfield
