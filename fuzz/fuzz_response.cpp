// Response curves (response.json, camera.responseCurve; written by calibrate): read, then
// anchored at a black level as process does.
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/process/hdr.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  const auto path = fuzz::writeInput("response.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expectCleanFailure([&] {
    ResponseCurve curve = readResponseFile(path);
    for (const auto& v : curve.linear)
      for (const double x : v)
        fuzz::check(std::isfinite(x), "a response curve read with a value that is not finite");
    anchorAtBlack(curve, 8);
    for (const auto& v : curve.linear)
      for (const double x : v)
        fuzz::check(std::isfinite(x), "a response curve anchored into a value that is not finite");
  });
  return 0;
}
