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
  if (w <= 0 || h <= 0 || !std::isfinite(scale) || scale == 0)
    fail("{}: implausible PFM header ({}x{}, scale {})", path.string(), w, h, scale);
  checkImageSize(path, w, h);
  header.get();  // the single whitespace byte after the scale
  const auto offset = static_cast<size_t>(header.tellg());
  const int channels = magic == "PF" ? 3 : 1;
  const size_t expected =
      static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels) * 4;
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

void checkImageSize(const fs::path& path, long long width, long long height) {
  if (width < 1 || height < 1 || width > (1 << 20) || height > (1 << 20) ||
      static_cast<unsigned long long>(width) * static_cast<unsigned long long>(height) >
          kMaxImagePixels)
    fail("{}: {}x{} pixels: not an image luxfield decodes (at most {} pixels, 2^28)", path.string(),
         width, height, kMaxImagePixels);
}

void checkDeclaredPixels(const fs::path& path, long long width, long long height) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) fail("{}: cannot read its size ({})", path.string(), ec.message());
  const unsigned long long pixels =
      static_cast<unsigned long long>(width) * static_cast<unsigned long long>(height);
  if (pixels > 2048ull * bytes + (1ull << 16))
    fail(
        "{}: the header declares {}x{} pixels, more than a file of {} bytes can hold: the file is "
        "damaged",
        path.string(), width, height, bytes);
}

ImageHeader readImageHeader(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("{}: cannot open", path.string());
  char head[64] = {0};
  in.read(head, sizeof head);
  const size_t n = static_cast<size_t>(in.gcount());
  const auto* u = reinterpret_cast<const unsigned char*>(head);
  auto be32 = [&](size_t at) {
    return (uint32_t{u[at]} << 24) | (uint32_t{u[at + 1]} << 16) | (uint32_t{u[at + 2]} << 8) |
           uint32_t{u[at + 3]};
  };
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 8 &&
      std::memcmp(u, kPng, 8) == 0) {  // the IHDR chunk comes first: length, "IHDR", width, height
    if (n < 24 || std::memcmp(head + 12, "IHDR", 4) != 0)
      fail("{}: corrupt PNG: no IHDR chunk", path.string());
    const long long w = be32(16), h = be32(20);
    checkImageSize(path, w, h);
    checkDeclaredPixels(path, w, h);
    return {static_cast<int>(w), static_cast<int>(h)};
  }
  if (n >= 4 && (std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0))
    return detail::readTiffHeader(path);
  if (n >= 4 && u[0] == 0x76 && u[1] == 0x2f && u[2] == 0x31 && u[3] == 0x01)
    return detail::readExrHeader(path);
  if (n >= 2 && head[0] == 'P' && (head[1] == 'F' || head[1] == 'f')) {
    std::istringstream header(std::string(head, n));
    std::string magic;
    long long w = 0, h = 0;
    header >> magic >> w >> h;
    if (!header || (magic != "PF" && magic != "Pf")) fail("{}: not a PFM file", path.string());
    checkImageSize(path, w, h);
    return {static_cast<int>(w), static_cast<int>(h)};
  }
  fail("{}: not a PNG, TIFF, EXR or PFM image", path.string());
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
