// The camera simulator: what a lab with a camera, printed slides and a translation stage would
// have on disk after measuring a (virtual) luminaire, written as a capture folder that
// `luxfield process` turns back into a light field.
//
// For each view and slide the luminaire's irradiance on M (measureSlides, at `oversample`
// times the output resolution) is photographed as a bracket of exposures:
//   Setup A: the sensor is M (image row 0 = the window's top row);
//   Setup B: a Lambertian screen (radiance albedo E / pi) seen by an oblique camera above the
//            board: tilted by `tilt`, a shift lens (principal point off centre) keeping the
//            window in the frame, radial distortion k1, k2, natural cos^4 vignetting.
// Sensor: electrons = K * signal * X + dark rate * t, Poisson shot noise (Gaussian
// approximation), read noise, full well; then the camera's nonlinear response and 8-bit
// quantisation (png8), or linear 16-bit PNG / TIFF or float EXR. Exposure times come from the
// camera's 1/3-stop ladder, bracketed around the image's brightness; dark frames for every
// time used; Setup B adds a photographed calibration target and its reference points.
#pragma once

#include <filesystem>
#include <string>

#include "luxfield/acquire/simulate.h"
#include "luxfield/capture/camera.h"
#include "luxfield/capture/format.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield {

struct CameraSimSpec {
  int width = 0, height = 0;  // camera pixels; 0: A the output x oversample, B 2000 x 2000
  int oversample = 2;         // resolution of the simulated irradiance, times the output's
  int exposures = 3;          // per slide
  double ratio = 4;           // between successive exposures
  std::string format =
      "png8";        // png8 (nonlinear response), png16, tiff16 (linear), exr (linear float)
  int channels = 3;  // 1: a grey camera (the green channel's light), 3: RGB
  bool noise = true;
  double fullWell = 40000, readNoise = 8,
         darkRate = 200;  // electrons, electrons RMS, electrons / s
  double aperture = 8, iso = 100;
  // The code of no light (a pedestal the sensor adds before the response): 8-bit codes for png8,
  // 16-bit codes for png16 / tiff16, the value for exr; written as camera.blackLevel.
  double blackLevel = 0;
  // A reference for `luxfield calibrate`, photographed by the same camera (same sensitivity,
  // response, black level and noise): a uniform irradiance on the sensor (A) or on the screen
  // (B), written to referenceDir (new or empty) as reference.json, its bracket and dark frames.
  std::filesystem::path referenceDir;  // empty: none
  double referenceIrradiance = 0;      // W/m^2; 0: a quarter of the capture's brightest
  // Setup B camera.
  double cameraDistance = 1.5;  // metres in front of the screen
  double cameraHeight = 0.35;   // above the window centre, in window heights
  double tilt = 0.087;          // radians, downwards
  double k1 = -0.06, k2 = 0.015;
  uint64_t seed = 1;
};

struct CameraSimReport {
  int images = 0, darkFrames = 0;
  double measureSeconds = 0, writeSeconds = 0;
  double samplingError = 0;
};

// Writes DIR/capture.json, DIR/views/*, DIR/dark/* (and DIR/calibration.png for B; the reference
// folder when asked). DIR must not exist or be empty. Returns the capture as readCapture would
// read it; its camera.gain is the true one, also kept in simulated.gain.
CaptureSpec writeSimulatedCapture(const Luminaire& lum, const SimulationSpec& sim,
                                  const CameraSimSpec& cam, const std::filesystem::path& dir,
                                  CameraSimReport* report = nullptr);

// The camera mapping the simulator uses for Setup B (exact: a plane seen by a pinhole).
ScreenMapping simulatedScreenMapping(const LightFieldGeometry& g, const CameraSimSpec& cam,
                                     int width, int height);

}  // namespace luxfield
