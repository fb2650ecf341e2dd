// The paper's simulated configuration (Section 6.1): Setup A, grid step 5.068 mm / 4 =
// 1.267 mm = 7 pixels of a 27.15 mm x 18.1 mm, 150 x 100 sensor, S 20 mm in front of the
// lens, sensor 35 mm behind S. Shared by the benchmarks; `views` per axis (41 in the paper).
#pragma once

#include "luxfield/lightfield/geometry.h"

namespace luxfield {

inline LightFieldGeometry paperGeometry(int views) {
  LightFieldGeometry g;
  g.zS = 0.02;
  g.d = 0.035;
  g.Nu = g.Nv = views;
  g.du = g.dv = 5.068e-3 / 4;
  g.W = 150;
  g.H = 100;
  g.ds = 27.15e-3 / 150;
  g.dt = 18.1e-3 / 100;
  g.sw = g.sh = 7;
  return g;
}

}  // namespace luxfield
