// Photons binned on a plane: what a particle renderer gets from a light field, measured with the
// sampler's own photons (not the projection's code), for comparison with project() and a truth.
#pragma once

#include <cstdint>

#include "luxfield/image/image.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/sampling/emission.h"

namespace luxfield {

struct PhotonProjection {
  Image irradiance;  // the plane as project() lays it out (row 0 at the top), W/m^2
  double relativeNoise =
      0;                // the estimate's own relative RMSE (luminance), from the photons' spread
  Color flux{0, 0, 0};  // of every photon emitted (estimates the sampler's emitted flux)
  uint64_t photons = 0;
};

// `photons` independent photons (a PCG32 stream per block of 2^16, seeded from `seed`), each
// propagated straight from S to the plane z = spec.distance and binned with power / photons.
PhotonProjection splatPhotons(const EmissionSampler& sampler, const ProjectionSpec& spec,
                              uint64_t photons, uint64_t seed = 1);

}  // namespace luxfield
