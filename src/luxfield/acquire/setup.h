// A measurement's geometry as a user asks for it (the CLI's simulate flags, the demo's setups,
// Python): the setup, the view grid, the dual's width or the grid step, the gap, the distance
// from S to the sensor or screen, the window's size and resolution, and whether to snap the
// pitch. One function turns it into the light field's geometry with its errors, each naming its
// parameter (the CLI maps them to its flags).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "luxfield/acquire/simulate.h"

namespace luxfield {

struct SetupRequest {
  Setup setup = Setup::A;
  std::string basis = "bellq";
  int viewsU = 9, viewsV = 9;
  // Exactly one: the printed dual's width (the grid step is width / the basis's dual width in
  // steps) or the grid step itself.
  std::optional<double> dualWidth, spacing;
  double gap = 0.02;        // front plane to S, m
  double distance = 0.035;  // S to the sensor (A) or the screen (B), m
  double windowWidth = 0.02715,
         windowHeight = 0.0181;  // the sensor's or the screen window's size, m
  int resX = 150, resY = 100;    // its pixels
  bool snapPitch = false;        // make the pitch a whole fraction of the grid step (pixels kept)
};

// The CLI's defaults for setup A (a 41 x 41 Mag-Lite-sized grid of 5.068 mm duals, a 27.15 x
// 18.1 mm sensor of 150 x 100 pixels 35 mm behind S) or B (a 1.2 m screen of 300 x 300 pixels
// 750 mm behind S); Python's simulate starts from them.
SetupRequest defaultSetupRequest(Setup setup);

// The geometry: grid step, pitch, the moving window's shift, validated. `notes`: what snapping
// changed, one line per axis.
LightFieldGeometry setupGeometry(const SetupRequest& request,
                                 std::vector<std::string>* notes = nullptr);

// The simulation of that geometry with the simulator's other settings at their defaults.
SimulationSpec setupSimulation(const SetupRequest& request,
                               std::vector<std::string>* notes = nullptr);

}  // namespace luxfield
