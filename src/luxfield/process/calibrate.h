// Calibrating a capture's units (docs/CAPTURE.md "Absolute units"): the camera's gain
// from photographs of a reference of known irradiance, taken with the capture's camera.
//
// A reference folder holds reference.json and its images:
// {
//   "format": "luxfield-reference", "version": 1,
//   "irradiance": 2.5 | [r, g, b],   W/m^2 on the sensor (setup A: the camera without its filter
//                                    under a uniform field) or on the screen (setup B)
//   "reflectance": 0.8,              B: the screen's diffuse reflectance (default screen.albedo)
//   "region": [x0, y0, x1, y1],      optional: the pixels that see the reference (default: A the
//                                    middle 80 % of the image, B the window on the screen)
//   "exposures": [{"file", "time", "aperture", "iso"}, ...],   a bracket (aperture and ISO
//                                    default to the capture's camera)
//   "darkFrames": [{"file", "time", "iso"}, ...]  optional: else the capture's of the same time
// }
//
// The gain is what `process` divides by (camera.gain): the merged linear value v / X of a
// reference pixel = gain x E (A), or gain x (reflectance E / pi) x cos^4 (B), with v anchored at
// camera.blackLevel and, for 8-bit images, the response recovered jointly from the capture's
// brackets and the reference's. That curve is written beside the new capture.json and used by
// process, so the gain refers to the very curve it was measured with.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/capture/format.h"
#include "luxfield/process/hdr.h"

namespace luxfield {

struct ReferenceSpec {
  std::filesystem::path file;  // reference.json; images relative to its folder
  std::array<double, 3> irradiance{};
  double reflectance = 0;                    // B; 0: the capture's screen albedo
  std::optional<std::array<int, 4>> region;  // [x0, y0, x1, y1), pixels
  std::vector<CaptureExposure> exposures;
  std::vector<CaptureDark> darks;
  nlohmann::json raw;
};

// PATH is a reference folder (with reference.json) or the file itself. Aperture and ISO default
// to the capture's camera. Errors name the file and key.
ReferenceSpec readReference(const std::filesystem::path& path, const CaptureSpec& capture);

struct CalibrationResult {
  double gain = 0;  // the channels' mean
  std::array<double, 3> channelGain{};
  double spread = 0;  // relative standard deviation of the pixels' gains (green)
  size_t pixels = 0;  // used (well exposed, in the region)
  std::array<int, 4> region{};
  double reflectance = 0;  // B
  ResponseCurve response;  // anchored at the black level
  std::vector<std::string> notes;
};

CalibrationResult calibrateCapture(const CaptureSpec& capture, const ReferenceSpec& reference);

// A new capture folder OUT (new or empty, not the capture's): capture.json with the gain, the
// calibration's record and every image path pointing at the original files; response.json (8-bit
// images) as camera.responseCurve. The capture folder is only read.
void writeCalibratedCapture(const CaptureSpec& capture, const ReferenceSpec& reference,
                            const CalibrationResult& result, const std::filesystem::path& out);

}  // namespace luxfield
