// PFM (Portable Float Map): "PF" (RGB) or "Pf" (grey), "W H", scale (negative: little-endian),
// then float32 rows from the bottom of the image to the top.
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {

void writePfm(const fs::path& path, const Image& image) {
  if (image.channels() != 1 && image.channels() != 3)
    fail("{}: PFM holds 1 or 3 channels, image has {}", path.string(), image.channels());
  if (image.empty()) fail("{}: refusing to write an empty image", path.string());
  AtomicOutput out(path);
  {
    std::ofstream f(out.tempPath(), std::ios::binary);
    if (!f) fail("{}: cannot open for writing", path.string());
    const bool little = std::endian::native == std::endian::little;
    f << (image.channels() == 3 ? "PF" : "Pf") << "\n"
      << image.width() << " " << image.height() << "\n"
      << (little ? "-1.0" : "1.0") << "\n";
    const auto rowFloats = static_cast<size_t>(image.width() * image.channels());
    for (int y = image.height() - 1; y >= 0; --y)
      f.write(reinterpret_cast<const char*>(image.pixel(0, y)),
              static_cast<std::streamsize>(rowFloats * sizeof(float)));
    f.flush();
    if (!f) fail("{}: write failed", path.string());
  }
  out.commit();
}

Image readPfm(const fs::path& path) {
  const std::string bytes = readTextFile(path);
  std::istringstream header(bytes);
  std::string magic;
  long w = 0, h = 0;
  double scale = 0;
  header >> magic >> w >> h >> scale;
  if (!header || (magic != "PF" && magic != "Pf")) fail("{}: not a PFM file", path.string());
  if (w <= 0 || h <= 0 || w > 1 << 20 || h > 1 << 20 || !std::isfinite(scale) || scale == 0)
    fail("{}: implausible PFM header ({}x{}, scale {})", path.string(), w, h, scale);
  header.get();  // the single whitespace byte after the scale
  const auto offset = static_cast<size_t>(header.tellg());
  const int channels = magic == "PF" ? 3 : 1;
  const size_t expected = static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels) * 4;
  if (bytes.size() - offset != expected)
    fail("{}: PFM data is {} bytes, header says {}x{}x{} floats ({} bytes)", path.string(),
         bytes.size() - offset, w, h, channels, expected);
  Image image(static_cast<int>(w), static_cast<int>(h), channels);
  const bool fileLittle = scale < 0;
  const bool swap = fileLittle != (std::endian::native == std::endian::little);
  const size_t rowFloats = static_cast<size_t>(w) * static_cast<size_t>(channels);
  for (long y = 0; y < h; ++y) {
    const char* src = bytes.data() + offset + static_cast<size_t>(h - 1 - y) * rowFloats * 4;
    float* dst = image.pixel(0, static_cast<int>(y));
    for (size_t i = 0; i < rowFloats; ++i) {
      uint32_t u;
      std::memcpy(&u, src + 4 * i, 4);
      if (swap) u = __builtin_bswap32(u);
      std::memcpy(dst + i, &u, 4);
    }
  }
  return image;
}

void writeImage(const fs::path& path, const Image& image) {
  const std::string e = lowerExtension(path);
  if (e == ".exr") return writeExr(path, image);
  if (e == ".png") return writePng(path, image, {.bitDepth = 16});
  if (e == ".pfm") return writePfm(path, image);
  fail("{}: unknown image extension '{}' (use .exr, .png or .pfm)", path.string(), e);
}

Image readImage(const fs::path& path) {
  const std::string e = lowerExtension(path);
  if (e == ".exr") return readExr(path);
  if (e == ".png") return readPng(path);
  if (e == ".pfm") return readPfm(path);
  if (e == ".tif" || e == ".tiff") return readTiff(path);
  fail("{}: unknown image extension '{}' (use .exr, .png, .tif or .pfm)", path.string(), e);
}

}  // namespace luxfield
