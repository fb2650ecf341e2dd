// calibrate's reference.json (docs/CAPTURE.md 4b) against a real capture (fuzz/data/captureA):
// read, then calibrated; a gain that comes out is finite and positive.
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/process/calibrate.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  static const CaptureSpec capture = [] {
    const auto d = fuzz::scratch() / "capture";
    std::filesystem::copy(LUXFIELD_FUZZ_DIR "/data/captureA", d,
                          std::filesystem::copy_options::recursive |
                              std::filesystem::copy_options::overwrite_existing);
    std::filesystem::create_directories(fuzz::scratch() / "reference");
    return readCapture(d);
  }();
  const auto path = fuzz::scratch() / "reference" / "reference.json";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  fuzz::expectCleanFailure([&] {
    const ReferenceSpec ref = readReference(path, capture);
    const CalibrationResult r = calibrateCapture(capture, ref);
    fuzz::check(std::isfinite(r.gain) && r.gain > 0,
                "calibrate gave a gain that is not finite and positive");
  });
  return 0;
}
