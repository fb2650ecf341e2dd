// Light field files (.lf.exr): OpenEXR with luxfield's header attributes.
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/lightfield/format.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  const auto path = fuzz::writeInput("in.lf.exr", {reinterpret_cast<const char*>(data), size});
  fuzz::expectCleanFailure([&] {
    const LightField lf = readLightField(path);
    const auto flux = lf.totalFlux();
    fuzz::check(std::isfinite(flux[0]) && std::isfinite(flux[1]) && std::isfinite(flux[2]),
                "non-finite flux of a light field read");
    (void)lightFieldHeader(lf).dump();
    const LightFieldGeometry& g = lf.geometry();
    (void)lf.radiance(TwoPlaneRay{g.centre.x, g.centre.y, g.centre.x, g.centre.y});
  });
  return 0;
}
