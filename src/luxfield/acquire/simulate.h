// Simulated acquisition (docs/METHOD.md sections 1-3): a virtual luminaire measured exactly as the
// paper's two setups would.
//
// Setup A: a camera whose lens is the filter at S; the sensor is M at distance d behind it and
// moves with the filter. Setup B: the filter in an opaque board, a Lambertian screen at the
// screen distance photographed by a calibrated camera; the light source moves on a translation
// stage, so relative to it the filter and the screen window move together. In both, view
// (m, n) integrates Eq. 5 over the whole filter support and each sensor pixel's area:
//
//   E_mn[k, j] = 1 / A_pixel  integral_pixel integral_S  T_mn(u, v) L(u, v, s, t) cos^2 / R^2  du
//   dv ds dt
//
// with the prefilter's transmittance T_mn:
//   dual:    the basis's dual, printed as a positive and a negative slide (filters.h) measured
//            separately and combined E = sP E+ - sN E- (or the ideal signed filter,
//            --ideal-filter);
//   box:     an open square aperture one grid step wide (Levoy-Hanrahan / Halle's low-pass);
//   pinhole: a point aperture at the filter centre (classical near-field photometry), scaled
//            by du dv so that all three estimate the same quantity.
// The 4D integral per pixel uses randomized quasi-Monte Carlo with 4 independent replicates; a
// pilot on a subset of views picks the sample count for the target relative RMSE, and the
// achieved error over all pixels is reported.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "luxfield/capture/format.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/lightfield/raylist.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield {

// How Eq. 5 is integrated: backward Monte Carlo for any luminaire (per pixel, over the filter),
// forward photon splatting for any luminaire with an area filter (the model's own emitted rays,
// each added to every view whose filter it passes: efficient for small emitters behind
// collimating optics), or exactly (projector_exact.h) for the thin-lens slide projector; auto
// picks the exact integral where it exists and backward Monte Carlo otherwise.
enum class Integrator { Auto, Exact, MonteCarlo, Forward };
std::string toString(Integrator i);
Integrator parseIntegrator(const std::string& s);

struct NoiseSpec {
  bool enabled = false;
  double fullWell = 40000;  // electrons at saturation; the brightest pixel is exposed to 80 %
  double readNoise = 8;     // electrons RMS
  double darkCurrent = 20;  // electrons per pixel per exposure (subtracted by a dark frame)
  int bits = 12;            // ADC over the full well
  bool median5x5 = false;   // Setup B's 5x5 median filter against dark-current noise
};

struct SimulationSpec {
  Setup setup = Setup::A;
  LightFieldGeometry geometry;  // complete (views, spacing, window, pitch, shift, zS, d)
  std::string basis = "bellq";
  Prefilter prefilter = Prefilter::Dual;
  bool idealFilter = false;  // dual: the exact signed filter instead of the printed slides
  double printDpi = 1016;    // dual: resolution of the printed slides
  double accuracy = 0.005;   // target relative RMSE of the sampling
  Integrator integrator = Integrator::Auto;
  int maxSamplesPerPixel = 4096;
  int64_t maxPhotons = int64_t{1} << 28;  // forward: the most photons emitted
  uint64_t seed = 1;
  NoiseSpec noise;
  // Setup B only: the screen's albedo and the camera's distance above it (for its cos^4 falloff,
  // removed again by the calibration).
  double screenAlbedo = 0.8, cameraDistance = 1.0;
};

struct SimulationReport {
  double relativeError = 0;  // estimated relative RMSE of the sampling (or of the exact integral)
  int samplesPerPixel = 0;   // Monte Carlo; 0 for the exact integral
  double seconds = 0;
  bool exact = false;
  // The exact integral checked against Monte Carlo on a sample of pixels: their relative RMS
  // difference and the Monte Carlo estimate's own relative error there.
  double checkDifference = 0, checkNoise = 0;
  int checkPixels = 0;
  int pixelSplit = 1;   // exact: every pixel integrated as pixelSplit x pixelSplit
  int64_t photons = 0;  // forward: photons emitted
};

// The measurement before any camera: for every view the irradiance on M through the positive
// and the negative slide (for printed slides without their scale factors, so that
// E = scalePositive positive - scaleNegative negative; for the ideal signed filter its positive
// and negative parts with scale 1; box and pinhole have no negative part: zeros). Noise free.
// Layout as LightField's views. This is what a camera simulator photographs (process layer).
struct MeasuredSlides {
  LightFieldGeometry geometry;
  std::vector<float> positive, negative;
  bool hasNegative = false;
  double scalePositive = 1, scaleNegative = 1;
  double relativeError = 0;  // of the sampling, as SimulationReport
  int samplesPerPixel = 0;
  bool controlVariate = false;
  double seconds = 0;
  bool exact = false;
  double checkDifference = 0, checkNoise = 0;
  int checkPixels = 0;
  int pixelSplit = 1;   // exact: every pixel integrated as pixelSplit x pixelSplit
  int64_t photons = 0;  // forward: photons emitted
};
MeasuredSlides measureSlides(const Luminaire& lum, const SimulationSpec& spec);

// The same measurement of a ray set, by forward splatting (the estimator of Integrator::Forward
// with each ray's own flux): every ray adds its flux times the filter's weight at its point on S
// to the M pixel it crosses, in every view it passes. No camera, no noise; the spec's
// integrator, setup and noise are not used. relativeError is the rays' own noise per view pixel.
MeasuredSlides measureRays(const RayList& rays, const SimulationSpec& spec);

// Fails with a clear error for an impossible geometry or option.
LightField simulate(const Luminaire& lum, const SimulationSpec& spec,
                    SimulationReport* report = nullptr);

}  // namespace luxfield
