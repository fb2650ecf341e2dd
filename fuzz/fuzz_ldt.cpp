// EULUMDAT (.ldt) photometric files: the reader and the far field it gives (every symmetry).
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/photometry/eulumdat.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  const auto path = fuzz::writeInput("in.ldt", {reinterpret_cast<const char*>(data), size});
  fuzz::expectCleanFailure([&] {
    const IesProfile p = eulumdatProfile(readEulumdat(path));
    fuzz::check(std::isfinite(p.totalFlux()), "non-finite flux of an EULUMDAT file read");
    for (const Vec3 d : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 0), Vec3(0.3, -0.5, 0.81)}) {
      const double v = p.intensity(normalize(d));
      fuzz::check(std::isfinite(v), "non-finite intensity of an EULUMDAT file read");
    }
  });
  return 0;
}
