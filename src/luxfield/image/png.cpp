// libpng reports errors by longjmp. The functions that call libpng own no object whose state
// changes after setjmp (their buffers live in the caller), and the error branch then throws.
#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

struct PngErrorState {
  char message[256] = {0};
};

void pngError(png_structp png, png_const_charp msg) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof(state->message), "%s", msg);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(FILE* f) const {
    if (f) std::fclose(f);
  }
};

constexpr double kMetresPerInch = 0.0254;

}  // namespace

void writePng(const fs::path& path, const Image& image, const PngWriteOptions& opt) {
  if (opt.bitDepth != 8 && opt.bitDepth != 16)
    fail("{}: PNG bit depth must be 8 or 16, got {}", path.string(), opt.bitDepth);
  if (image.empty()) fail("{}: refusing to write an empty image", path.string());
  if (image.channels() > 4)
    fail("{}: PNG holds at most 4 channels, image has {}", path.string(), image.channels());
  AtomicOutput out(path);

  // Quantize first (no libpng state yet).
  const int w = image.width(), h = image.height(), nc = image.channels();
  const int bytesPerSample = opt.bitDepth / 8;
  const double maxValue = opt.bitDepth == 16 ? 65535.0 : 255.0;
  const bool hasAlpha = nc == 2 || nc == 4;
  std::vector<unsigned char> bytes(static_cast<size_t>(w) * static_cast<size_t>(h) *
                                   static_cast<size_t>(nc * bytesPerSample));
  size_t k = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < nc; ++c) {
        double v = image.at(x, y, c);
        if (!std::isfinite(v)) v = 0;
        v = std::clamp(v, 0.0, 1.0);
        const bool isAlpha = hasAlpha && c == nc - 1;
        if (opt.srgbEncode && !isAlpha) v = linearToSrgb(v);
        const auto q = static_cast<unsigned>(std::lround(v * maxValue));
        if (bytesPerSample == 2) {
          bytes[k++] = static_cast<unsigned char>(q >> 8);  // PNG is big-endian
          bytes[k++] = static_cast<unsigned char>(q & 0xff);
        } else {
          bytes[k++] = static_cast<unsigned char>(q);
        }
      }
  std::vector<png_bytep> rows(static_cast<size_t>(h));
  const size_t rowBytes = static_cast<size_t>(w) * static_cast<size_t>(nc * bytesPerSample);
  for (int y = 0; y < h; ++y)
    rows[static_cast<size_t>(y)] = bytes.data() + rowBytes * static_cast<size_t>(y);

  std::unique_ptr<FILE, FileCloser> file(std::fopen(out.tempPath().c_str(), "wb"));
  if (!file) fail("{}: cannot open for writing ({})", path.string(), std::strerror(errno));
  PngErrorState state;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    fail("{}: out of memory in libpng", path.string());
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    fail("{}: cannot write PNG: {}", path.string(), state.message);
  }
  png_init_io(png, file.get());
  static constexpr int kColorTypes[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                        PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), opt.bitDepth,
               kColorTypes[nc - 1], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (opt.dpi > 0) {
    const auto ppm = static_cast<png_uint_32>(std::lround(opt.dpi / kMetresPerInch));
    png_set_pHYs(png, info, ppm, ppm, PNG_RESOLUTION_METER);
  }
  if (opt.srgbEncode) png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (opt.compression >= 0) png_set_compression_level(png, std::min(opt.compression, 9));
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0)
    fail("{}: write failed ({})", path.string(), std::strerror(errno));
  file.reset();
  out.commit();
}

namespace {

struct PngReadBuffers {
  std::vector<unsigned char> bytes;
  std::vector<png_bytep> rows;
  png_uint_32 width = 0, height = 0;
  int channels = 0;
  PngInfo meta;
};

// All libpng reading happens here; this function owns no object with a destructor, and the
// buffers live in the caller's frame, so a longjmp from libpng is safe. Returns false on error.
bool readPngRaw(FILE* file, PngReadBuffers& buf, PngErrorState& state) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::snprintf(state.message, sizeof(state.message), "out of memory in libpng");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_set_sig_bytes(png, 8);
  png_set_user_limits(png, 1u << 16, 1u << 16);
  png_read_info(png, info);
  buf.width = png_get_image_width(png, info);
  buf.height = png_get_image_height(png, info);
  if (static_cast<uint64_t>(buf.width) * buf.height >
      kMaxImagePixels) {  // before anything is allocated or decoded
    std::snprintf(state.message, sizeof(state.message),
                  "%ux%u pixels, more than the %zu pixels luxfield decodes",
                  static_cast<unsigned>(buf.width), static_cast<unsigned>(buf.height),
                  kMaxImagePixels);
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  const int colorType = png_get_color_type(png, info);
  int bitDepth = png_get_bit_depth(png, info);
  if (colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colorType == PNG_COLOR_TYPE_GRAY && bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (bitDepth < 8) bitDepth = 8;
  buf.meta.bitDepth = bitDepth;
  png_uint_32 ppmX = 0, ppmY = 0;
  int unit = 0;
  if (png_get_pHYs(png, info, &ppmX, &ppmY, &unit) && unit == PNG_RESOLUTION_METER) {
    buf.meta.hasPhys = true;
    buf.meta.pixelsPerMetreX = ppmX;
    buf.meta.pixelsPerMetreY = ppmY;
    buf.meta.dpiX = ppmX * kMetresPerInch;
    buf.meta.dpiY = ppmY * kMetresPerInch;
  }
  png_read_update_info(png, info);
  buf.channels = png_get_channels(png, info);
  const size_t rowBytes = png_get_rowbytes(png, info);
  buf.bytes.resize(rowBytes * buf.height);
  buf.rows.resize(buf.height);
  for (png_uint_32 y = 0; y < buf.height; ++y) buf.rows[y] = buf.bytes.data() + rowBytes * y;
  png_read_image(png, buf.rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

Image readPng(const fs::path& path, PngInfo* infoOut) {
  std::unique_ptr<FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) fail("{}: cannot open ({})", path.string(), std::strerror(errno));
  unsigned char signature[8] = {0};
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    fail("{}: not a PNG file", path.string());
  (void)readImageHeader(path);  // the size, checked before libpng allocates or decodes anything
  PngErrorState state;
  PngReadBuffers buf;
  if (!readPngRaw(file.get(), buf, state))
    fail("{}: corrupt PNG: {}", path.string(), state.message);
  if (buf.channels < 1 || buf.channels > 4) fail("{}: unsupported PNG layout", path.string());

  Image image(static_cast<int>(buf.width), static_cast<int>(buf.height), buf.channels);
  const bool wide = buf.meta.bitDepth == 16;
  const double scale = wide ? 1.0 / 65535.0 : 1.0 / 255.0;
  float* dst = image.data().data();
  const size_t n = image.data().size();
  const unsigned char* b = buf.bytes.data();
  for (size_t i = 0; i < n; ++i) {
    const unsigned v = wide ? (unsigned(b[2 * i]) << 8) | b[2 * i + 1] : b[i];
    dst[i] = static_cast<float>(v * scale);
  }
  if (infoOut) *infoOut = buf.meta;
  return image;
}

}  // namespace luxfield
