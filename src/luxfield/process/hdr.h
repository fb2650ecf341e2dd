// High dynamic range from bracketed exposures: camera response recovery and the merge.
//
// A shot is an image of pixel codes z (0 .. levels - 1; for linear inputs the raw values) with
// its relative exposure X = time * (ISO / 100) / aperture^2. The camera maps sensor exposure
// E * X through an unknown monotone response f to codes, z = f(E X); the inverse response
// g(z) = ln f^-1(z) is recovered from the shots themselves:
//   Debevec & Malik 1997: least squares over sampled pixels i and shots j of
//     sum w(z_ij) [g(z_ij) - ln E_i - ln X_j]^2 + lambda sum_z w(z) g''(z)^2,   g(mid) = 0,
//   with the hat weight w(z) = min(z - zmin, zmax - z) + 1;
//   Robertson, Borman & Stevenson 1999: alternate E_i = sum w X_j I(z_ij) / sum w X_j^2 and
//     I(m) = mean of E_i X_j over the observations with code m, normalised I(mid) = 1,
//   with their Gaussian weight, on a random subset of pixels.
// Both give a curve normalised to 1 at the middle code: the linear value of code z is
// "relative exposure" with f^-1(mid) = 1. A capture with a black level (the code of no light)
// anchors the curve there too (anchorAtBlack): v(black) = 0, v(128) = 1, the only normalisation
// a recovered curve has and the unit a capture's radiometric gain refers to (docs/CAPTURE.md).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/image/image.h"

namespace luxfield {

struct ResponseCurve {
  std::string method = "linear";  // debevec, robertson or linear
  int levels = 256;
  std::vector<std::array<double, 3>> linear;  // per code and channel; empty for "linear"
  double black = 0;  // "linear": the raw value of no light, subtracted (a table has it built in)
  // The linear value of code z in channel c (for "linear": z minus the black level).
  double value(double z, int c) const {
    if (linear.empty()) return z - black;
    const int i = std::clamp(static_cast<int>(z + 0.5), 0, levels - 1);
    return linear[static_cast<size_t>(i)][static_cast<size_t>(c)];
  }
};

struct Shot {
  Image codes;      // 1 or 3 channels (grey is used for all three)
  double exposure;  // relative exposure X
};

struct ResponseOptions {
  int samples = 250;       // pixel locations (Debevec), or the subset size / 100 (Robertson)
  double smoothness = 50;  // lambda (Debevec)
  int iterations = 300;    // Robertson (stops earlier once converged)
  uint64_t seed = 1;
};

// Pixels for the recovery, from any number of brackets (each of its own scene): per channel,
// the codes of one pixel through its bracket and the bracket's exposures. add() checks the
// bracket (8-bit codes, two or more shots of one size) and picks `count` pixels per channel,
// spread over the code range (Debevec's selection) or at random (Robertson's use of all).
struct ResponseSamples {
  struct Series {
    std::vector<double> X;
    std::vector<int> z;
  };
  std::array<std::vector<Series>, 3> series;
  int brackets = 0;
  void add(const std::vector<Shot>& shots, int count, bool spreadCodes, uint64_t seed = 1);
};
ResponseCurve recoverResponseDebevec(const ResponseSamples& data, const ResponseOptions& opt = {});
ResponseCurve recoverResponseRobertson(const ResponseSamples& data,
                                       const ResponseOptions& opt = {});

// Anchors a curve at the camera's black level (a code, 0 .. levels - 1, fractional allowed):
// every channel becomes (R(z) - R(black)) / (R(mid) - R(black)), so that no light reads 0 and
// the middle code 1; codes below the black level (noise around it) read negative. Idempotent.
// For "linear" it sets `black` (there in raw values, the caller converts the code).
void anchorAtBlack(ResponseCurve& curve, double black);

// A curve as a file (docs/CAPTURE.md, `luxfield calibrate` writes it): {"format":
// "luxfield-response", "version": 1, "method", "levels": 256, "linear": [[r, g, b] x 256]}.
nlohmann::json responseToJson(const ResponseCurve& curve);
ResponseCurve readResponseFile(const std::filesystem::path& file);  // errors name the file and key

// From one bracket. Both need 8-bit codes (levels 256) and at least two shots of the same size,
// in order of exposure or not. Fail with a clear message otherwise.
ResponseCurve recoverResponseDebevec(const std::vector<Shot>& shots,
                                     const ResponseOptions& opt = {});
ResponseCurve recoverResponseRobertson(const std::vector<Shot>& shots,
                                       const ResponseOptions& opt = {});

// How the merge weighs each exposure's estimate v / X of a pixel (8-bit inputs):
//   Hat:         Debevec & Malik's hat w(z) alone;
//   HatExposure: w(z) X, which for shot-noise-limited sensors approaches the inverse variance
//                of v / X (longer exposures count more; the default);
//   Robertson:   w(z) X^2, Robertson et al.'s weighting.
enum class MergeWeighting { Hat, HatExposure, Robertson };
MergeWeighting parseMergeWeighting(const std::string& s);  // hat, exposure, robertson
std::string toString(MergeWeighting w);

struct MergeOptions {
  // Codes at or below `underexposed` and at or above `saturated` get no weight; for linear
  // inputs the thresholds are in raw values (set saturated = inf for float EXR).
  double underexposed = 3, saturated = 252;
  bool linearInputs = false;  // weight w = X (Poisson-optimal) instead of the hat
  MergeWeighting weighting = MergeWeighting::HatExposure;
};

struct MergeStats {
  size_t pixels = 0;
  // Pixels with a channel that has no valid exposure: saturated in every shot (the shortest
  // one's value is kept, a lower bound), or too dark in every shot (the longest one's value).
  size_t saturatedEverywhere = 0;
  size_t underexposedEverywhere = 0;
};

// The merged image in units of linear value per unit exposure (3 channels). darks, when not
// empty, holds one dark frame (codes) per shot, taken at the same exposure with the shutter
// closed, whose linear value is subtracted before dividing by X.
Image mergeHdr(const std::vector<Shot>& shots, const ResponseCurve& response,
               const std::vector<const Image*>& darks, const MergeOptions& opt,
               MergeStats* stats = nullptr);

}  // namespace luxfield
