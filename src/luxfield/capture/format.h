// The capture-folder format: capture.json and the camera images of a real (or simulated)
// measurement (docs/CAPTURE.md), read by `luxfield process` and written by the camera simulator.
//
// capture.json (lengths carry units, times are seconds):
// {
//   "format": "luxfield-capture", "version": 1,
//   "setup": "A" | "B", "basis": "bellq", "prefilter": "dual" | "box" | "pinhole",
//   "geometry": {"views": [Nu, Nv], "dualWidth": "5.068mm" (or "spacing": grid step),
//                "gap": "20mm", "distance": "35mm" (S to the sensor / screen),
//                "window": ["27.15mm", "18.1mm"], "resolution": [150, 100]},
//   "slides": {"scalePositive": sP, "scaleNegative": sN,           (dual; from `luxfield filters`)
//              "dpi": 1016, "dualWidth": "5.068mm"},              (the print they belong to;
//              optional)
//   "camera": {"response": "debevec" | "robertson" | "linear", "smoothness": 50,
//              "aperture": 8, "iso": 100,                            (defaults for every shot)
//              "gain": K,  (linear value per unit exposure per W/m^2 (A) or W/(m^2 sr) (B);
//                           absent: the light field is in relative units)
//              "blackLevel": 16,  (the code of no light; the linear value is 0 there)
//              "responseCurve": "response.json",  (a curve to use instead of recovering one)
//              "saturation": 252, "underexposure": 3,                 (codes, or raw values for
//              linear) "intrinsics": {"focalLength": px, "principalPoint": [cx, cy], "k1": 0, "k2":
//              0},  (B) "screenCorners": [[x, y] x 4]  (window corners in the image: bottom-left,
//                                              bottom-right, top-right, top-left as seen on M)
//              or "referencePoints": [{"image": [x, y], "screen": ["0.1m", "0.2m"]}, ...]},  (B)
//   "screen": {"albedo": 0.8, "size": ["1.2m", "1.2m"]},              (B; size optional)
//   "darkFrames": [{"file": "dark/t0.01.png", "time": 0.01, "iso": 100}, ...],
//   "images": [{"view": [m, n], "slide": "positive" | "negative" | "open",
//               "exposures": [{"file": "...", "time": 0.01, "aperture": 8, "iso": 100}, ...]},
//               ...],
//   "calibration": {...}  (written by `luxfield calibrate`: where the gain came from; not read)
// }
// Every problem is reported with the file (and JSON key) it is in; nothing is guessed.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/capture/camera.h"
#include "luxfield/lightfield/lightfield.h"

namespace luxfield {

// The paper's two setups: A, a camera whose lens is the filter (the sensor is M); B, the filter
// in a board, a diffuse screen at M photographed by a calibrated camera.
enum class Setup { A, B };
std::string toString(Setup s);
Setup parseSetup(const std::string& s);  // "A", "B"

// How the camera's images become linear: the response recovered from brackets of 8-bit images
// (Debevec-Malik or Robertson), or linear images (16-bit, float) as they are.
enum class ResponseMethod { Debevec, Robertson, Linear };
std::string toString(ResponseMethod m);
ResponseMethod parseResponseMethod(const std::string& s);  // "debevec", "robertson", "linear"

struct CaptureExposure {
  std::filesystem::path file;  // relative to the capture folder
  double time = 0, aperture = 0, iso = 0;
  double relative() const { return time * (iso / 100) / (aperture * aperture); }
};

struct CaptureShot {
  int m = 0, n = 0;
  std::string slide;  // positive, negative or open
  std::vector<CaptureExposure> exposures;
};

struct CaptureDark {
  std::filesystem::path file;
  double time = 0, iso = 0;
  // Taken for this exposure: the same time (to 1e-6) and ISO.
  bool matches(const CaptureExposure& x) const {
    return std::abs(time - x.time) <= 1e-6 * x.time && iso == x.iso;
  }
};

struct CaptureSpec {
  std::filesystem::path dir;
  Setup setup = Setup::A;
  std::string basis = "bellq";
  Prefilter prefilter = Prefilter::Dual;
  LightFieldGeometry geometry;
  double scalePositive = 1, scaleNegative = 1;
  // The print the scale factors belong to (checked against them, process/check.h): slides.dpi
  // (default 1016, `luxfield filters`' default), slides.dualWidth (default: the geometry's dual
  // width), slides.ideal (the camera simulator's exact signed filter: scales 1 and 1).
  double slidesDpi = 1016;
  std::optional<double> slidesDualWidth;
  bool idealSlides = false;
  ResponseMethod response = ResponseMethod::Debevec;
  double smoothness = 50;
  double gain = 0;  // 0: relative units; else within [kMinGain, kMaxGain]
  // The code of no light: 8-bit codes (0 .. 255) for a recovered response, the images' own codes
  // for linear ones (0 .. 65535 for 16 bits, the value for float). Subtracted: the linear value
  // of a pixel is 0 at the black level (docs/CAPTURE.md, "Absolute units").
  double blackLevel = 0;
  std::filesystem::path responseCurve;  // relative to dir; empty: recover the response
  double saturation = 252, underexposure = 3;
  // Setup B.
  Intrinsics intrinsics;
  std::vector<Vec2> imagePoints,
      screenPoints;  // screen: metres from the window's bottom-left corner
  double albedo = 0.8;
  std::optional<Vec2> screenSize;  // B: the screen's physical size (the window must fit on it)
  std::vector<CaptureDark> darks;
  std::vector<CaptureShot> shots;
  nlohmann::json raw;  // the file as read (kept in the light field's provenance)
};

// camera.gain's range (merged value per W/m^2): wide enough for any camera, narrow enough that
// irradiance = value / gain stays far inside a float.
inline constexpr double kMinGain = 1e-12, kMaxGain = 1e24;

// A bracket's exposures must be distinct (relative exposures at least 1 % apart): "" when they
// are, else what is repeated ("the same exposure twice (1/8 s at f/8 ISO 100 ...)").
std::string repeatedExposure(const std::vector<CaptureExposure>& bracket);

// Reads and validates DIR/capture.json: every key, the grid's completeness (each view has the
// slides its prefilter needs, exactly once), files present, dark frames for every exposure.
CaptureSpec readCapture(const std::filesystem::path& dir);
// Writes DIR/capture.json (the camera simulator's side).
void writeCaptureJson(const CaptureSpec& spec);

}  // namespace luxfield
