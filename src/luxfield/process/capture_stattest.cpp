// The camera simulator at its physical settings (irradiance simulated at twice the output
// resolution, independently of the direct run): processed against the direct simulation within
// the camera tolerance plus both runs' sampling errors. Heavy: label `statistical`.
#include <gtest/gtest.h>

#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/process/camerasim.h"
#include "luxfield/process/capture.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

class SpanLuminaire final : public Luminaire {
 public:
  explicit SpanLuminaire(LightField lf) : lf_(std::move(lf)) {}
  std::string name() const override { return "span"; }
  nlohmann::json parameters() const override { return nlohmann::json::object(); }
  Spectrum radiance(Vec3 o, Vec3 w) const override {
    if (!(w.z > 0)) return {0, 0, 0};
    return lf_.radianceUnclamped(toTwoPlane(lf_.geometry(), o, w), Reconstruction::Exact);
  }
  std::optional<EmittedRay> sample(Rng&) const override { return std::nullopt; }
  Spectrum totalFlux() const override { return lf_.totalFlux(); }
  ExitRegion exitRegion() const override { return {-1, 1, -1, 1, 1}; }

 private:
  LightField lf_;
};

double relativeL2(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    den += static_cast<double>(b[i]) * b[i];
  }
  return std::sqrt(num / den);
}

}  // namespace

TEST(CaptureStat, OversampledCaptureMatchesAnIndependentDirectSimulation) {
  const fs::path root = fs::temp_directory_path() / ("luxfield_capture_stat_" + std::to_string(::getpid()));
  fs::remove_all(root);
  for (luxfield::Setup setup : {luxfield::Setup::A, luxfield::Setup::B}) {
    SCOPED_TRACE(toString(setup));
    LightFieldGeometry g;
    g.zS = 0.01;
    g.d = setup == Setup::A ? 0.03 : 0.06;
    g.Nu = g.Nv = 5;
    g.du = g.dv = 2e-3;
    g.W = g.H = 20;
    g.ds = g.dt = 0.5e-3;
    g.sw = g.sh = 4;
    const SpanLuminaire lum(makeSpanLightField(g, {}, beamCoefficients(3e-3, 0.12, g.d)));
    SimulationSpec spec;
    spec.setup = setup;
    spec.geometry = g;
    spec.accuracy = 0.005;
    CameraSimSpec cam;
    cam.width = cam.height = setup == Setup::A ? 40 : 240;
    cam.oversample = 2;
    CameraSimReport cr;
    const CaptureSpec capture = writeSimulatedCapture(lum, spec, cam, root / toString(setup), &cr);
    const LightField processed = processCapture(capture, {});
    SimulationReport direct;
    const LightField lf = simulate(lum, spec, &direct);
    const double camera = setup == Setup::A ? 0.03 : 0.04;  // the unit test's tolerances
    EXPECT_LT(relativeL2(processed.viewData(), lf.viewData()),
              camera + 3 * std::hypot(cr.samplingError, direct.relativeError));
    EXPECT_NEAR(processed.totalFlux()[1] / lf.totalFlux()[1], 1, 0.02);

  }
  fs::remove_all(root);
}

}  // namespace luxfield
