// A measured light field in the lighting industry's formats: a TM-25 ray file (its near field,
// photons from the emission sampler) and an LM-63 far field (intensity per direction).
#pragma once

#include <cstdint>
#include <string>

#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/sampling/emission.h"

namespace luxfield {

// Lumens per watt applied to the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B of a radiometric
// light field when no absolute luminous flux is given (the photopic peak efficacy).
inline constexpr double kPeakEfficacy = 683.0;

struct RayExport {
  uint64_t count = 1000000;
  uint64_t seed = 1;
  std::string source;  // the light field file, for the text block
};

// N photons from the sampler, positions in mm on S in the luminaire frame, unit directions,
// radiant flux per ray (mean of R, G, B of the photon's power / N), scaled so that the fluxes sum
// to the light field's Eq. 10 flux (mean of R, G, B) exactly. Deterministic for a seed (parallel,
// one random stream per block).
RaySet emitRays(const EmissionSampler& sampler, const RayExport& options);

struct FarFieldSpec {
  double resolutionDeg = 1;  // vertical and horizontal step
  uint64_t rays = 4000000;   // photons binned (randomized quasi-Monte Carlo)
  uint64_t seed = 1;
  double luminousFlux = 0;  // lm; 0: Y times 683 lm/W for W/m^2 light fields, Y as is otherwise
  std::string source;       // for the keyword block
};

// Type C, vertical 0..90 (all light leaves S towards +z, LM-63's nadir), horizontal 0..360;
// candela = luminous flux in the direction bin centred on each grid angle / its solid angle
// (the bin around gamma = 0 is a cap shared by all horizontal angles). Luminous opening:
// the extent of S covered by the basis supports (metres, rectangular).
IesProfile farFieldIes(const EmissionSampler& sampler, const FarFieldSpec& spec);

// The far field a ray set itself implies: its rays binned by direction alone (the same bins and
// layout as farFieldIes; rays into the -z hemisphere are left out). Luminous opening: the rays'
// start box; photometric centre ([_LUXFIELD_CENTRE]): its centre. `rays` of the spec is not used.
IesProfile farFieldIesOfRays(const RaySet& rays, const FarFieldSpec& spec);

}  // namespace luxfield
