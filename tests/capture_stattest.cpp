// The camera simulator at its physical settings (irradiance simulated at twice the output
// resolution, independently of the direct run): processed against the direct simulation within
// the camera tolerance plus both runs' sampling errors. Heavy: label `statistical`.
#include <gtest/gtest.h>

#include "luxfield/acquire/acquire_testutil.h"
#include "luxfield/acquire/camerasim.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/process/capture.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

using testing::relativeL2;
using testing::SpanLuminaire;

}  // namespace

TEST(CaptureStat, OversampledCaptureMatchesAnIndependentDirectSimulation) {
  const fs::path root =
      fs::temp_directory_path() / ("luxfield_capture_stat_" + std::to_string(::getpid()));
  fs::remove_all(root);
  for (luxfield::Setup setup : {luxfield::Setup::A, luxfield::Setup::B}) {
    SCOPED_TRACE(toString(setup));
    const LightFieldGeometry g = testing::smallGeometry(setup == Setup::A ? 0.03 : 0.06);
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
