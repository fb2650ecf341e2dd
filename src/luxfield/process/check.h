// Checking a capture folder before processing it (docs/CAPTURE.md "Checking a
// capture"): everything that can be known in seconds, from capture.json, the images' headers and,
// when asked, a subsample of the pixels of each bracket's shortest, middle and longest exposure.
//
// Errors make `luxfield check` exit 1 and `luxfield process` refuse the folder; warnings are
// listed (process stops on them too unless told to accept them). The capture folder is only read.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/capture/format.h"
#include "luxfield/image/image.h"

namespace luxfield {

struct CheckFinding {
  std::string where;  // a file, or capture.json with its key (empty: `what` names it)
  std::string what;
  // A warning that a processing option resolves ("snap pitch": ProcessOptions::snapPitch); the
  // CLI names its flag.
  std::string option = {};
  std::string line() const { return where.empty() ? what : where + ": " + what; }
};

// One bracket (view and slide) as its pixels show it, from a subsample of every 4th pixel of
// every 4th row.
struct ShotCheck {
  int m = 0, n = 0;
  std::string slide;
  int exposures = 0;
  double coverage = 0;      // share of pixels with a well-exposed sample (not saturated in the
                            // shortest exposure, not underexposed in the longest)
  double saturated = 0;     // share saturated in the shortest exposure
  double underexposed = 0;  // share underexposed in the longest exposure
  double smallestRatio = 0, largestRatio = 0;  // between successive relative exposures
};

struct CheckOptions {
  bool pixels = true;  // decode a subsample of the pixels (coverage, saturation, the contact sheet)
  // Above this share of pixels saturated even in the shortest exposure, a warning.
  double saturatedWarning = 0.005;
};

struct CaptureCheck {
  std::vector<CheckFinding> errors, warnings;
  std::optional<CaptureSpec> spec;  // when capture.json could be read
  std::vector<ShotCheck> shots;     // with pixels
  int images = 0, darkFrames = 0, cameraWidth = 0, cameraHeight = 0, bitDepth = 0;
  double darkMedianCode =
      0;  // 8 bits, with pixels: the shortest dark frame's median (vs camera.blackLevel)
  double expectedScalePositive = 0,
         expectedScaleNegative = 0;                 // dual: from the basis and the print
  double estimatedSeconds = 0, estimatedBytes = 0;  // processing, on this machine's cores
  Image contactSheet;  // every view's middle exposure (positive or open slide), with pixels
  Image coveragePlot;  // per view and slide, the coverage as a grid of grey cells, with pixels
  bool ok() const { return errors.empty(); }
  nlohmann::json toJson() const;
};

// Never throws for a bad folder: every problem found is a finding.
CaptureCheck checkCapture(const std::filesystem::path& dir, const CheckOptions& options = {});

// The scale factors the declared basis, dual width and print resolution give (what `luxfield
// filters` writes into filters.json); {1, 1} for the simulator's ideal signed filter.
std::pair<double, double> expectedSlideScales(const CaptureSpec& spec);

}  // namespace luxfield
