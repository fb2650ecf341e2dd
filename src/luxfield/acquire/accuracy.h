// How accurate a simulated measurement is, and why.
//
//  - Evaluation planes: where a light field is judged against its luminaire's ground truth (the
//    far plane: a projector's focus plane or 75 cm; the near plane a quarter of that), sized to
//    the beam from the model's own photons.
//  - The error budget of a measurement: beside the total relative RMSE of the luminance against
//    the truth on each plane, its parts, each measured by simulating again with one cause
//    removed: the basis limit (ideal dual, no noise: the best light field in the span at this
//    grid, up to the simulation's own sampling noise, which is taken out in quadrature), the
//    print (printed slides against the ideal dual), the sensor noise (with the median), the
//    simulation's sampling error (two seeds), and the truncation: the share of the model's
//    flux that no view and window measures.
//  - The blur model behind the planner (plan.h): a light field in the two-plane basis seen on a
//    plane at distance D beyond S is the truth blurred by the basis-and-filter kernel on S scaled
//    by |1 - D / d| and the pixel kernel on M scaled by D / d (docs/METHOD.md section 1: the ray
//    through u on S and s on M meets the plane at u + (s - u) D / d).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/acquire/simulate.h"
#include "luxfield/image/image.h"
#include "luxfield/image/metrics.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield {

// Where the luminaire's light goes, from its own forward photons: the flux-weighted
// [q, 1 - q] quantiles of the position on the plane z = zS and of the direction's slopes
// (dx/dz, dy/dz), per axis.
struct BeamExtent {
  double uMin = 0, uMax = 0, vMin = 0, vMax = 0;      // on z = zS
  double sxMin = 0, sxMax = 0, syMin = 0, syMax = 0;  // slopes
  // The quantile box of the beam on the plane z, symmetric about the axis: half width, height.
  double halfWidthAt(double z, double zS) const;
  double halfHeightAt(double z, double zS) const;
};
// The flux-weighted q and 1 - q quantiles of values with weights (value, weight); sorts vw.
std::pair<double, double> weightedRange(std::vector<std::pair<double, double>>& vw, double q);

BeamExtent beamExtent(const Luminaire& lum, double zS, double quantile = 5e-4,
                      int64_t photons = 1 << 18, uint64_t seed = 7);

// The views cover the beam's [q, 1 - q] extent on S with this q (the planner, the study and the
// default evaluation planes use the same).
inline constexpr double kCoverageQuantile = 2e-3;

struct EvaluationPlane {
  std::string name;  // "far", "near"
  ProjectionSpec plane;
};
// The luminaire's far plane (the projector's focus distance, 75 cm for the others).
double farPlaneDistance(const Luminaire& lum);
// A plane at z from the front plane, sized to hold what is brighter than 2 % of the peak on a
// coarse picture of the whole beam (the quantile box), with a 10 % margin; square pixels of a whole
// number of tenths of a millimetre, resX across.
EvaluationPlane evaluationPlane(const Luminaire& lum, const std::string& name, double z, int resX,
                                const BeamExtent& beam, double zS);
// far and near (a quarter of far) planes.
std::vector<EvaluationPlane> defaultEvaluationPlanes(const Luminaire& lum, int resX = 300,
                                                     double zS = 0.02);

struct PlaneBudget {
  std::string name;
  double distance = 0;
  double total = 0;  // the measurement against the truth
  double basisLimit =
      0;             // ideal dual, no noise, sampling noise and truth noise taken out in quadrature
  double print = 0;  // printed slides against the ideal dual (0 when not printed)
  double noise = 0;  // sensor noise and median (0 without noise)
  double sampling = 0;  // the simulation's sampling noise on this plane (0 for the exact integral)
  double truthError = 0;  // the ground truth's own estimated error
};

struct ErrorBudget {
  std::vector<PlaneBudget> planes;
  double truncation = 0;  // share of the model's flux outside the measured views and windows
  double samplingRelativeRmse = 0;  // the simulation's own estimate per view pixel (its provenance)
  std::string integrator;
  int simulations = 1;  // runs it took
  double seconds = 0;
  nlohmann::json toJson() const;
};

struct BudgetOptions {
  double truthAccuracy = 0.005;  // of the ground truth on each plane
  int64_t truthMaxPhotons = int64_t{1} << 29;
  bool parts = true;  // the re-simulations (false: total and truncation only)
};

// The budget of `measured`, the result of simulate(lum, spec). Re-simulates as described above.
ErrorBudget errorBudget(const Luminaire& lum, const SimulationSpec& spec,
                        const LightField& measured, const std::vector<EvaluationPlane>& planes,
                        const BudgetOptions& options = {});

// The share of the model's flux that the measurement's views and windows do not hold: each
// forward photon weighted by 1 - sum_mn T_mn(u) [s in window mn] with the ideal dual (the box for
// box and pinhole), whose shifts sum to one.
double truncatedFlux(const Luminaire& lum, const LightFieldGeometry& g, const std::string& basis,
                     Prefilter prefilter, int64_t photons = 1 << 20, uint64_t seed = 11);

// The simulation spec as JSON (stored in a simulated light field's provenance) and back.
nlohmann::json simulationSpecToJson(const SimulationSpec& spec);
SimulationSpec simulationSpecFromJson(const nlohmann::json& j, const LightFieldGeometry& geometry);

// The blur model: the averaged-over-shifts kernel of measuring with `prefilter` and reconstructing
// with `basis`, k(x) = integral phi(y) phiDual(y - x) dy in grid units, tabulated on [-4, 4].
struct BlurKernel {
  double step = 0;        // grid units per tap
  std::vector<double> k;  // taps, centred, integrating to 1
};
BlurKernel basisKernel(const std::string& basis, Prefilter prefilter);
// The truth blurred as a light field on S-grid du and M pitch ds (d from S to M) would show it on
// `plane` (zS from the front to S): the planner's predicted reconstruction. The M pixels blur by
// their shift-averaged kernel (a triangle of half width (D / d) ds), except where they fall on
// the plane's own pixels (`alignedM`: D = d with ds the plane's pitch and the grids aligned, where
// the reconstruction is the truth averaged over the same pixels).
Image predictedReconstruction(const Image& truth, const ProjectionSpec& plane,
                              const BlurKernel& kernelS, double du, double ds, double d, double zS,
                              bool alignedM = false);

}  // namespace luxfield
