// Planning a measurement (docs/ACCURACY.md): the setup, view grid, filter width, gap,
// sensor or screen distance, window size and resolution that reach a target relative RMSE of
// the luminance on the planes a user cares about, and what that costs.
//
// The rules (accuracy.h's blur model). A light field measured with grid step du on S and pixel
// pitch ds on M (d beyond S), seen on a plane D beyond S, is the truth blurred by the S kernel
// scaled by |1 - D / d| du and the M kernel scaled by (D / d) ds:
//  - the directional resolution is set by ds / d; on the plane D = d it is the only blur, and
//    there the reconstruction is the truth box-filtered by the M pixels (the dual's shifts sum
//    to one). So M is put on the far plane (setup B, the screen at the far plane; setup A can
//    only hold d at a camera's sensor distance) and ds made the far plane's evaluation pitch,
//    its pixel grid aligned with the evaluation pixels;
//  - the spatial resolution is set by du, which blurs every plane off M by |1 - D / d| du: the
//    grid step is the largest whole number of M pixels whose predicted error, the truth itself
//    blurred by the model (predictedReconstruction) at each plane, is at most 70 % of the target;
//  - the views cover the beam on S (its flux-weighted 0.05-99.95 % extent from the model's own
//    photons), the windows hold its slopes over the filter support; the remaining 80 % of the
//    target in quadrature is left to sampling (forward photons to 60 % of the target per view
//    pixel, which projects to about a third of it) and to what the blur model leaves out.
// The prediction uses the model's truth at the two planes, so a plan holds for whatever the
// model is given (another slide, another filament offset). Without a model (aperture and beam
// only), the planner plans for a uniform disc emitting a uniform, hard-edged cone.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/simulate.h"

namespace luxfield {

struct PlanRequest {
  double accuracy = 0.03;      // target relative RMSE of the luminance on every plane
  double zNear = 0, zFar = 0;  // planes, metres from the front plane (0: the model's defaults)
  int resX = 300;              // evaluation pixels across the far plane
  std::string setup = "auto";  // auto, A or B
  std::string basis = "bellq";
  Prefilter prefilter = Prefilter::Dual;
  double gap = 0.02;              // S in front of the front plane
  double sensorDistance = 0.035;  // setup A's sensor behind S
  int maxViews = 65;              // per axis
  int exposures = 3;
  double secondsPerPhoto = 20;  // acquisition: positioning and exposure per photograph
  uint64_t seed = 1;
  // Pilot simulations (the chosen measurement with the ideal filter, judged on the planes) that
  // correct the blur model where it under-predicts, the grid chosen again after each; 0: the
  // blur model alone.
  int pilots = 2;
};

// One pilot: the measurement it simulated, what the model predicted for it and what it gave.
struct PilotRun {
  SimulationSpec spec;  // what it simulated
  double du = 0;
  int views = 0;
  std::vector<double> predicted, measured;  // per plane
  double seconds = 0;
};

struct PlanOption {
  Setup setup = Setup::B;
  bool feasible = false;
  std::string reason;             // why not, when not feasible
  SimulationSpec spec;            // complete; the geometry's views cover the beam
  std::vector<double> predicted;  // per plane: the blur model's error
  int photographs = 0;            // views x slides x exposures
  double lightFieldBytes = 0;     // float32 views
  double cameraBytes = 0;         // 16-bit RGB photographs at twice the output resolution
  double acquisitionSeconds = 0, processingSeconds = 0, simulationSeconds = 0;
  int64_t photons = 0;  // forward: the estimated photon count
};

struct Plan {
  PlanRequest request;
  std::string luminaire;                // the model's name, or "cone" for aperture + beam
  std::vector<EvaluationPlane> planes;  // far, near
  BeamExtent beam;
  PlanOption chosen;
  std::vector<PlanOption> considered;  // every setup tried, the chosen one among them
  std::vector<PilotRun> pilots;        // in order; the chosen option follows the last one
  bool pilotConfirmed = false;  // the last pilot simulated the chosen option and met the target
  nlohmann::json toJson() const;
};

Plan planMeasurement(const Luminaire& lum, const PlanRequest& request);

// The blur model's correction on one plane: its error times `factor`, at least `floor`.
struct ModelCorrection {
  double factor = 1, floor = 0;
};
// After a pilot that predicted `predicted` (the model with correction c) and measured `measured`:
// where the prediction is of the error's size, the factor grows by their ratio (and 5 %), since the
// prediction already holds the earlier pilots' factor; where it is ~0 (a plane on M) or the floor,
// the floor rises to what was measured. Never lower.
ModelCorrection correctModel(ModelCorrection c, double predicted, double measured, double accuracy);

// The model planned for without a luminaire: a uniform disc of the aperture's diameter in z = 0
// emitting a uniform radiance into a hard-edged cone of the beam's full angle about +z.
std::unique_ptr<Luminaire> makeConeBeam(double aperture, double beamFullAngle);

}  // namespace luxfield
