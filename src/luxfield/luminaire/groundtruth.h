// The true irradiance of a luminaire model on a plane z = distance > 0, straight from the
// model, with the same plane and image conventions as lightfield/projection.h:
//
//   E(x) = integral over z = 0 of L(q -> x) cos^2 / R^2 dA_q,    cos = z / R,
//
// averaged over each pixel: a 4D integral (pixel area x exit region) per pixel, by randomized
// quasi-Monte Carlo (a rank-1 Kronecker sequence with independent random shifts). K = 8
// independent replicates give each pixel's standard error; the run doubles the samples until
// the estimated relative RMSE of the image (sqrt(mean variance) / sqrt(mean E^2)) is below
// the target, or the sample limit is reached.
#pragma once

#include "luxfield/image/image.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield {

struct GroundTruthSpec {
  ProjectionSpec plane;             // distance, size, res, centre (method ignored)
  double targetRelativeRmse = 0.005;
  int minSamplesPerPixel = 64;
  int maxSamplesPerPixel = 1 << 16;
  uint64_t seed = 1;
};

struct GroundTruthResult {
  Image irradiance;            // RGB, W/m^2
  double relativeRmse = 0;     // the estimate for the returned image
  int samplesPerPixel = 0;
};

GroundTruthResult projectLuminaire(const Luminaire& lum, const GroundTruthSpec& spec);

// Forward check: splat `photons` sampled rays onto the same plane (power per pixel area).
Image splatLuminaire(const Luminaire& lum, const ProjectionSpec& plane, int64_t photons, uint64_t seed);

}  // namespace luxfield
