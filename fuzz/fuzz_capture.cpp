// Capture descriptions (capture.json of a capture folder, docs/CAPTURE.md).
#include "fuzz_util.h"
#include "luxfield/capture/format.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  fuzz::writeInput("capture.json", {reinterpret_cast<const char*>(data), size});
  fuzz::expectCleanFailure([&] { (void)readCapture(fuzz::scratch()); });
  return 0;
}
