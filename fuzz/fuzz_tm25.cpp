// IES TM-25 ray files.
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/photometry/tm25.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  const auto path = fuzz::writeInput("in.tm25", {reinterpret_cast<const char*>(data), size});
  fuzz::expectCleanFailure([&] {
    const RaySet rays = readTm25(path);
    for (size_t i = 0; i < rays.size(); ++i) {
      const Vec3 p = rays.position(i), d = rays.direction(i);
      fuzz::check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                  "non-finite ray position");
      fuzz::check(std::abs(length(d) - 1) < 1e-6, "a ray direction that is not unit");
      fuzz::check(rays.flux(i) >= 0 && std::isfinite(rays.flux(i)),
                  "a ray flux that is negative or not finite");
    }
  });
  return 0;
}
