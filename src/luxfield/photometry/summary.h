// The photometric summary a lighting designer reads first (docs/PHOTOMETRY.md, "The photometric
// summary"): the flux, the light output ratio where the lamps' flux is known, the downward flux
// fraction, the maximum intensity and its direction, the beam (50 %) and field (10 %) angles in
// the C0-C180 and C90-C270 planes, and the zonal flux in 10-degree bands of gamma. Of any type C
// far field: an IES or EULUMDAT file's, a light field's, a ray file's.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"

namespace luxfield {

struct PlaneAngles {
  double beam = 0, field = 0;  // degrees: the full angle between the 50 % (10 %) directions
  // The beam's edges as signed angles in the plane (degrees; + on the C side, - on C + 180).
  double beamLow = 0, beamHigh = 0;
};

struct PhotometricSummary {
  double flux = 0;                         // lm (or W for a radiometric far field)
  std::optional<double> lightOutputRatio;  // %, of the lamps' flux where it is known
  double downwardFraction = 0;             // %: the flux at gamma below 90 degrees (nadir is 0)
  double maxIntensity = 0, maxC = 0, maxGamma = 0;  // cd and its direction (degrees)
  PlaneAngles c0c180, c90c270;
  std::array<double, 18> zonalFlux{};  // gamma bands [0, 10), [10, 20), ... [170, 180]

  nlohmann::json toJson() const;
};

// lampFlux: the lamps' flux (lm), 0 where unknown (absolute photometry).
PhotometricSummary photometricSummary(const IesProfile& profile, double lampFlux = 0);

// The summary of a far field binned from n rays or photons, `farField(step)` binning them in bins
// of `step` degrees: the finest of 1, 2, 3 and 5 degrees whose brightest bin holds about 100 of
// them (at 1 degree, 100,000 rays of an LED put a few in a bin by the pole, and one ray more or
// less moves the maximum by half). `binDegrees` receives the step.
PhotometricSummary binnedSummary(const std::function<IesProfile(double)>& farField, uint64_t n,
                                 double* binDegrees = nullptr);

// A ray set's own far field: the flux, the downward fraction and the zonal flux summed from the
// rays themselves (exact: gamma is the angle from +z, LM-63's nadir); the maximum, beam and field
// angles of its rays binned by direction (farFieldIesOfRays, bins as binnedSummary chooses them).
// Watts become lumens at 683 lm/W, as `luxfield ies` does.
PhotometricSummary photometricSummaryOfRays(const RaySet& rays, double* binDegrees = nullptr);

}  // namespace luxfield
