#include "luxfield/acquire/setup.h"

#include "luxfield/basis/dual.h"
#include "luxfield/util/error.h"

namespace luxfield {

SetupRequest defaultSetupRequest(Setup setup) {
  SetupRequest r;
  r.setup = setup;
  r.viewsU = r.viewsV = 41;
  r.dualWidth = 0.005068;
  r.gap = 0.02;
  if (setup == Setup::A) {
    r.distance = 0.035;
    r.windowWidth = 0.02715;
    r.windowHeight = 0.0181;
    r.resX = 150;
    r.resY = 100;
  } else {
    r.distance = 0.75;
    r.windowWidth = r.windowHeight = 1.2;
    r.resX = r.resY = 300;
  }
  return r;
}

LightFieldGeometry setupGeometry(const SetupRequest& r, std::vector<std::string>* notes) {
  LightFieldGeometry g;
  if (r.viewsU < 1 || r.viewsV < 1)
    failParameter("views", "{}x{} is not a view grid", r.viewsU, r.viewsV);
  g.Nu = r.viewsU;
  g.Nv = r.viewsV;
  if (r.dualWidth.has_value() == r.spacing.has_value())
    failParameter("dual width", "give exactly one of the dual's width and the grid step");
  const auto positive = [](double v, const char* name) {
    if (!(v > 0)) failParameter(name, "must be a positive length, got {} m", v);
    return v;
  };
  g.du = g.dv =
      r.spacing ? positive(*r.spacing, "spacing")
                : positive(*r.dualWidth, "dual width") / makeBasisPair(r.basis).dualWidthInSteps();
  g.zS = positive(r.gap, "gap");
  const bool b = r.setup == Setup::B;
  g.d = positive(r.distance, b ? "screen distance" : "sensor distance");
  if (r.resX < 1 || r.resY < 1)
    failParameter(b ? "screen res" : "sensor res", "{}x{} is not a resolution", r.resX, r.resY);
  g.W = r.resX;
  g.H = r.resY;
  g.ds = positive(r.windowWidth, b ? "screen" : "sensor") / g.W;
  g.dt = positive(r.windowHeight, b ? "screen" : "sensor") / g.H;
  if (r.snapPitch) {
    std::vector<std::string> changed = snapPitchToGridStep(g, SnapKeeps::Pixels);
    if (notes) notes->insert(notes->end(), changed.begin(), changed.end());
  }
  setMovingWindow(g);
  g.validate();
  return g;
}

SimulationSpec setupSimulation(const SetupRequest& r, std::vector<std::string>* notes) {
  SimulationSpec spec;
  spec.setup = r.setup;
  spec.basis = r.basis;
  spec.geometry = setupGeometry(r, notes);
  return spec;
}

}  // namespace luxfield
