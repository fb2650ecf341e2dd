// Processing a capture folder (capture/format.h, docs/CAPTURE.md) into a light field: the
// response, the HDR merge with dark frames, Setup B's rectification, box resampling onto M's
// window, and the slides combined E = sP E+ - sN E-.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "luxfield/capture/format.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/process/hdr.h"

namespace luxfield {

struct ProcessOptions {
  bool median5x5 = false;  // on each merged camera image (against dark-current noise)
  std::optional<ResponseMethod> response;  // overrides capture.json's camera.response
  int supersample = 0;  // B: samples per output pixel and axis (0: enough for every camera pixel)
  bool snapPitch = false;  // adjust the output pitch so the window shift is whole pixels
  std::optional<ResponseCurve> knownResponse;  // a response calibrated before (skips recovery)
  std::optional<std::pair<int, int>>
      resolution;  // output pixels instead of geometry.resolution (same window)
  MergeWeighting weighting = MergeWeighting::HatExposure;
  // Hours of work are not lost: each view and slide, once merged and resampled, is
  // kept in workDir (one verified file each); with resume, those already there (their key: the
  // capture.json, the options, the images' sizes and times, the response) are used instead of
  // processed again. The caller removes workDir once the light field is written.
  std::optional<std::filesystem::path> workDir;
  bool resume = false;
  // Stop (throw Interrupted) once this many views and slides have been processed in this run
  // (0: no limit): a long processing split into sessions, each resumed from the work folder.
  int stopAfter = 0;
};

struct ProcessReport {
  int views = 0, images = 0, darkFrames = 0;
  std::string response;            // method used
  double homographyRmsPixels = 0;  // B: residual of the reference points
  size_t pixels = 0, saturatedEverywhere = 0, underexposedEverywhere = 0;
  double seconds = 0;
  int resumed = 0;                 // views and slides taken from the work folder
  std::vector<std::string> notes;  // what was used and rejected, one line each
};

LightField processCapture(const CaptureSpec& spec, const ProcessOptions& opt,
                          ProcessReport* report = nullptr);

// What processCapture refuses before it reads a pixel, for a camera of this size: the options
// against the images, the output geometry (a whole-pixel window shift), camera.responseCurve and
// the black level on it, Setup B's samples inside the camera image. `luxfield check` calls it,
// so whatever these steps of `process` refuse, `check` reports as an error.
void preflightCapture(const CaptureSpec& spec, const ProcessOptions& opt, int cameraWidth,
                      int cameraHeight);

namespace detail {
class CameraImages;
}

// The capture's camera as `process` reads it, for other photographs taken with it (calibrate's
// reference): images loaded as the merge wants them (8-bit codes, or raw values for linear
// inputs), checked to be of the capture's size and bit depth, and its response: given
// (camera.responseCurve) or recovered as process does, from the capture's brackets and `extra`
// ones, anchored at camera.blackLevel.
class CaptureCamera {
 public:
  explicit CaptureCamera(const CaptureSpec& spec);
  ~CaptureCamera();
  // Relative to the capture folder, or absolute; checked against the other images loaded here.
  Image load(const std::filesystem::path& path);
  // What it did goes into `notes`, one line each.
  ResponseCurve response(const std::vector<std::vector<Shot>>& extra,
                         std::vector<std::string>& notes);
  int bitDepth();  // of the capture's images (32: float)

 private:
  const CaptureSpec& spec_;
  std::unique_ptr<detail::CameraImages> images_;
};

}  // namespace luxfield
