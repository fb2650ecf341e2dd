// A measured ray set (a manufacturer's TM-25 ray file) measured into the light field's basis the
// way the paper measures a lamp, in software (docs/RAYFILES.md): each ray crosses S
// and M and adds its flux times the dual filter's weight at its point on S to the M pixel it
// crosses, in every view whose filter it passes (measureRays, the forward estimator of
// simulate). The geometric normalisation is the light field's own (Eq. 8), as for simulate.
//
// The frame is the ray set's: z = 0 is the front reference plane, +z the emission axis, so a
// projection of the imported light field and the rays' own binned irradiance show the same plane.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/acquire/simulate.h"
#include "luxfield/image/image.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/lightfield/projection.h"

namespace luxfield {

struct RayImportOptions {
  double gap = -1;             // S beyond the rays' start box (< 0: 5 % of the source's size)
  int viewsX = 0, viewsY = 0;  // view grid (0: from the spacing, or from the ray count)
  double spacing = 0;          // grid step on S (0: from the ray count)
  double distance = 0;         // M beyond S (0: from the directional pitch)
  int windowPixels = 0;        // window pixels across its wider axis (0: from the ray count)
  double lost = 0.01;  // share of the flux the window may leave out (the tails of the slopes)
  double maxAngle = 80.0 * 3.14159265358979323846 / 180;  // from the axis: steeper rays are lost
  double raysPerCoefficient = 20;  // the automatic grid: rays (with their overlap) per coefficient
  std::string basis = "bellq";
};

// The geometry chosen for a ray set and what it leaves out.
struct RayImportPlan {
  LightFieldGeometry geometry;
  double sourceSize = 0;          // the larger side of the rays' start box (x, y), metres
  double sourceZMax = 0;          // the start box's front, metres
  double slopeX = 0, slopeY = 0;  // half ranges of the window's slopes
  Color totalFlux{0, 0, 0};       // every ray
  double backwardShare = 0;       // flux of rays that do not go forward (dz <= 0)
  double steepShare = 0;          // flux of forward rays steeper than maxAngle
  double outsideShare = 0;        // flux of the rest outside the views and windows
  double raysPerCoefficient =
      0;  // the rays (each counted once per view it reaches) per lit coefficient
  int64_t rays = 0;
  nlohmann::json toJson() const;
};

RayImportPlan planRayImport(const RayList& rays, const RayImportOptions& options);

struct RayImportReport {
  double seconds = 0;
  double relativeNoise = 0;     // per view pixel (the rays' own photon noise)
  Color capturedFlux{0, 0, 0};  // the light field's Eq. 10 flux
};

// The light field of the ray set on the plan's geometry (ideal dual, no camera): unit is the rays'
// (W/m^2 for radiometric sets, lm/m^2 for photometric ones); provenance as given, with the plan
// and the import's figures added.
LightField importRays(const RayList& rays, const RayImportPlan& plan,
                      const RayImportOptions& options, const std::string& unit,
                      const std::string& description, nlohmann::json provenance,
                      RayImportReport* report = nullptr);

// The rays' own irradiance on the plane z = plane.distance (rays propagated straight from their
// start to it; those that start beyond it or go backward are not counted), flux per pixel area,
// with the rays per pixel (channel 0 of `counts`).
struct RayProjection {
  Image irradiance;
  Image counts;
  int64_t raysOnPlane = 0;
  double minRaysLit = 0, medianRaysLit = 0;  // over pixels with at least one ray
  double relativeNoise = 0;  // estimated relative RMSE of the picture (its own noise)
};
RayProjection projectRays(const RayList& rays, const ProjectionSpec& plane);

// An imported light field against the rays' own binned irradiance on the plane z = distance,
// square, centred on the axis, reaching halfAngle off the axis beyond the source (half width
// sourceHalf + distance tan(halfAngle)), at the finest resolution (of 64, 48, 32, 24, 16, 12, 8, 6,
// 4 pixels across) whose every lit reference pixel holds at least minRays rays. The bound is the
// acceptance of docs/RAYFILES.md: sqrt(noise^2 + 0.03^2), noise the reference's own.
struct RayComparison {
  ProjectionSpec plane;
  double referenceNoise = 0;  // relative RMSE of the binned rays (their own noise)
  double error = 0;           // relative RMSE of the luminance, light field against the rays
  double bound = 0;
  double minRaysLit = 0;
  Image reference, measured;
};
RayComparison compareWithRays(const LightField& lf, const RayList& rays, double distance,
                              double sourceHalf,
                              double halfAngle = 40.0 * 3.14159265358979323846 / 180,
                              double minRays = 400);

}  // namespace luxfield
