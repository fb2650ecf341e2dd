// A capture folder: capture.json and the camera images of a real (or simulated) measurement,
// and its processing into a light field (docs/CAPTURE.md).
//
// capture.json (lengths carry units, times are seconds):
// {
//   "format": "luxfield-capture", "version": 1,
//   "setup": "A" | "B", "basis": "bellq", "prefilter": "dual" | "box" | "pinhole",
//   "geometry": {"views": [Nu, Nv], "dualWidth": "5.068mm" (or "spacing": grid step),
//                "gap": "20mm", "distance": "35mm" (S to the sensor / screen),
//                "window": ["27.15mm", "18.1mm"], "resolution": [150, 100]},
//   "slides": {"scalePositive": sP, "scaleNegative": sN},          (dual; from `luxfield filters`)
//   "camera": {"response": "debevec" | "robertson" | "linear", "smoothness": 50,
//              "aperture": 8, "iso": 100,                            (defaults for every shot)
//              "gain": K,  (linear value per unit exposure per W/m^2 (A) or W/(m^2 sr) (B);
//                           absent: the light field is in relative units)
//              "saturation": 252, "underexposure": 3,                 (codes, or raw values for linear)
//              "intrinsics": {"focalLength": px, "principalPoint": [cx, cy], "k1": 0, "k2": 0},  (B)
//              "screenCorners": [[x, y] x 4]  (window corners in the image: bottom-left,
//                                              bottom-right, top-right, top-left as seen on M)
//              or "referencePoints": [{"image": [x, y], "screen": ["0.1m", "0.2m"]}, ...]},  (B)
//   "screen": {"albedo": 0.8, "size": ["1.2m", "1.2m"]},              (B; size optional)
//   "darkFrames": [{"file": "dark/t0.01.png", "time": 0.01, "iso": 100}, ...],
//   "images": [{"view": [m, n], "slide": "positive" | "negative" | "open",
//               "exposures": [{"file": "...", "time": 0.01, "aperture": 8, "iso": 100}, ...]}, ...]
// }
// Every problem is reported with the file (and JSON key) it is in; nothing is guessed.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "luxfield/acquire/simulate.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/process/camera.h"
#include "luxfield/process/hdr.h"

namespace luxfield {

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
};

struct CaptureSpec {
  std::filesystem::path dir;
  Setup setup = Setup::A;
  std::string basis = "bellq", prefilter = "dual";
  LightFieldGeometry geometry;
  double scalePositive = 1, scaleNegative = 1;
  std::string response = "debevec";
  double smoothness = 50;
  double gain = 0;  // 0: relative units
  double saturation = 252, underexposure = 3;
  // Setup B.
  Intrinsics intrinsics;
  std::vector<Vec2> imagePoints, screenPoints;  // screen: metres from the window's bottom-left corner
  double albedo = 0.8;
  std::optional<Vec2> screenSize;  // B: the screen's physical size (the window must fit on it)
  std::vector<CaptureDark> darks;
  std::vector<CaptureShot> shots;
  nlohmann::json raw;  // the file as read (kept in the light field's provenance)
};

// Reads and validates DIR/capture.json: every key, the grid's completeness (each view has the
// slides its prefilter needs, exactly once), files present, dark frames for every exposure.
CaptureSpec readCapture(const std::filesystem::path& dir);
// Writes DIR/capture.json (the camera simulator's side).
void writeCaptureJson(const CaptureSpec& spec);

struct ProcessOptions {
  bool median5x5 = false;    // on each merged camera image (against dark-current noise)
  std::string response;      // overrides capture.json's camera.response
  int supersample = 0;       // B: samples per output pixel and axis (0: enough for every camera pixel)
  bool snapPitch = false;    // adjust the output pitch so the window shift is whole pixels
  std::optional<ResponseCurve> knownResponse;  // a response calibrated before (skips recovery)
  std::optional<std::pair<int, int>> resolution;  // output pixels instead of geometry.resolution (same window)
  MergeWeighting weighting = MergeWeighting::HatExposure;
};

struct ProcessReport {
  int views = 0, images = 0, darkFrames = 0;
  std::string response;                  // method used
  double homographyRmsPixels = 0;        // B: residual of the reference points
  size_t pixels = 0, saturatedEverywhere = 0, underexposedEverywhere = 0;
  double seconds = 0;
  std::vector<std::string> notes;        // what was used and rejected, one line each
};

LightField processCapture(const CaptureSpec& spec, const ProcessOptions& opt, ProcessReport* report = nullptr);

// The camera's view of the screen (Setup B): from the window's metres to distorted pixels,
// fitted from the reference points (undistorted first, then a least-squares homography).
struct ScreenMapping {
  Intrinsics intrinsics;
  Homography screenToIdeal;  // screen metres -> undistorted pixels
  Vec2 toImage(Vec2 screen) const;             // screen metres -> distorted pixel
  Vec2 toScreen(Vec2 imagePixel) const;        // distorted pixel -> screen metres
  Vec2 normalised(Vec2 screen) const;          // screen metres -> normalised camera coordinates
  double rmsResidual = 0;                      // pixels, over the reference points
};
ScreenMapping fitScreenMapping(const Intrinsics& K, const std::vector<Vec2>& imagePoints,
                               const std::vector<Vec2>& screenPoints);

}  // namespace luxfield
