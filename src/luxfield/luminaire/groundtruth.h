// The true irradiance of a luminaire model on a plane z = distance > 0, straight from the
// model, with the same plane and image conventions as lightfield/projection.h, each pixel the
// mean irradiance over its area. Two independent estimators:
//
//  - Forward (default): the model's own emission sampler, photons binned where they cross the
//    plane: power / (photons x pixel area). Efficient for small emitters behind collimating
//    optics, where light reaches each point from a tiny part of the exit surface.
//  - Backward: E(x) = integral over z = 0 of L(q -> x) cos^2 / R^2 dA_q (cos = z / R), a 4D
//    integral per pixel (pixel area x exit region) of the backward-traced radiance, by
//    randomized quasi-Monte Carlo (a rank-1 Kronecker sequence with random shifts). Efficient
//    for broad sources such as the projector.
//
// Both run K = 8 independent replicates, which give each pixel's standard error; the work
// doubles until the estimated relative RMSE of the image, sqrt(mean variance) / sqrt(mean E^2),
// is below the target or the limit is reached.
#pragma once

#include "luxfield/image/image.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield {

enum class GroundTruthMethod { Forward, Backward };
std::string toString(GroundTruthMethod m);
GroundTruthMethod parseGroundTruthMethod(const std::string& s);  // "forward", "backward"

struct GroundTruthSpec {
  ProjectionSpec plane;  // distance, size, res, centre (method ignored)
  GroundTruthMethod method = GroundTruthMethod::Forward;
  double targetRelativeRmse = 0.005;
  int minSamplesPerPixel = 64;  // backward
  int maxSamplesPerPixel = 1 << 16;
  int64_t minPhotons = 1 << 20;  // forward
  int64_t maxPhotons = int64_t{1} << 30;
  uint64_t seed = 1;
};

struct GroundTruthResult {
  Image irradiance;         // RGB, W/m^2
  Image standardError;      // per pixel, same layout: the estimate's standard error
  double relativeRmse = 0;  // the estimate for the returned image
  int64_t samples = 0;      // backward: samples per pixel; forward: photons
};

GroundTruthResult projectLuminaire(const Luminaire& lum, const GroundTruthSpec& spec);

// Forward splatting of `photons` sampled rays onto the plane (power per pixel area), for one seed.
Image splatLuminaire(const Luminaire& lum, const ProjectionSpec& plane, int64_t photons,
                     uint64_t seed);

}  // namespace luxfield
