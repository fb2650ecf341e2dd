// The image readers as luxfield calls them: PNG, TIFF, OpenEXR and PFM (camera images of a
// capture, screen textures, projections), with the header-only size check before each.
#include "fuzz_util.h"
#include "luxfield/image/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // The format the content claims (the readers are chosen by extension; each must refuse the
  // others' bytes too).
  const char* ext = ".pfm";
  if (bytes.starts_with("\x89PNG"))
    ext = ".png";
  else if (bytes.starts_with("II*") || bytes.starts_with("MM"))
    ext = ".tif";
  else if (bytes.starts_with("v/1\x01"))
    ext = ".exr";
  const auto path = fuzz::writeInput(std::string("in") + ext, bytes);
  fuzz::expectCleanFailure([&] {
    const ImageHeader h = readImageHeader(path);
    const Image img = readImage(path);
    fuzz::check(img.width() == h.width && img.height() == h.height,
                "the header's size differs from the image read");
  });
  fuzz::expectCleanFailure([&] { (void)readImage(path); });
  return 0;
}
