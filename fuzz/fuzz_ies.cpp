// IES LM-63 photometric files (1986, 1991, 1995, 2002, 2019), TILT included.
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/photometry/ies.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  const auto path = fuzz::writeInput("in.ies", {reinterpret_cast<const char*>(data), size});
  fuzz::expectCleanFailure([&] {
    const IesProfile ies = readIes(path);
    for (const Vec3 d : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(1, 0, 0), Vec3(0.3, -0.5, 0.81)}) {
      const double v = ies.intensity(normalize(d));
      fuzz::check(std::isfinite(v), "non-finite intensity of an IES file read");
    }
  });
  return 0;
}
