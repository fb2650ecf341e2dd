// Differential: `check` against `process` on the same mutated capture.json (docs/RELIABILITY.md).
// Two small capture folders of real images (fuzz/data/captureA, linear 16-bit TIFFs of setup A;
// captureB, setup B with its reference points) are copied once; each input becomes the
// capture.json of both. Whatever `check` (its checks that need no pixels, as `process` runs them
// first) passes without error or warning, `process` must process: a refusal there is a finding,
// as is a light field that is not finite.
#include <cmath>

#include "fuzz_util.h"
#include "luxfield/process/capture.h"
#include "luxfield/process/check.h"

namespace {

const std::filesystem::path& folder(const char* name) {
  static const std::filesystem::path a = [] {
    const auto d = luxfield::fuzz::scratch() / "captureA";
    std::filesystem::copy(LUXFIELD_FUZZ_DIR "/data/captureA", d,
                          std::filesystem::copy_options::recursive |
                              std::filesystem::copy_options::overwrite_existing);
    return d;
  }();
  static const std::filesystem::path b = [] {
    const auto d = luxfield::fuzz::scratch() / "captureB";
    std::filesystem::copy(LUXFIELD_FUZZ_DIR "/data/captureB", d,
                          std::filesystem::copy_options::recursive |
                              std::filesystem::copy_options::overwrite_existing);
    return d;
  }();
  return name[0] == 'A' ? a : b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  for (const char* which : {"A", "B"}) {
    const std::filesystem::path& dir = folder(which);
    {
      std::ofstream out(dir / "capture.json", std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    const CaptureCheck check = checkCapture(dir, {.pixels = false});
    if (!check.ok() || !check.warnings.empty()) continue;
    try {
      const LightField lf = processCapture(*check.spec, {});
      for (const float v : lf.viewData())
        fuzz::check(std::isfinite(v), "process wrote a light field that is not finite");
    } catch (const Error& e) {
      std::fprintf(stderr, "luxfield fuzz: check passed, process refused: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
