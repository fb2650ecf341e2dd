// TIFF through libtiff: 8- and 16-bit unsigned and 32-bit float samples, 1 to 4 channels,
// contiguous (chunky) or separate planes, strips or tiles. libtiff's own messages are
// collected and reported with the file name.
#include <tiffio.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <string>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {
namespace {

thread_local std::string tiffMessage;

void tiffHandler(const char* module, const char* fmtString, va_list args) {
  char buffer[512];
  std::vsnprintf(buffer, sizeof(buffer), fmtString, args);
  tiffMessage = module ? std::string(module) + ": " + buffer : std::string(buffer);
}
void tiffSilent(const char*, const char*, va_list) {}

struct TiffCloser {
  void operator()(TIFF* t) const {
    if (t) TIFFClose(t);
  }
};

struct HandlerScope {
  TIFFErrorHandler oldError, oldWarning;
  HandlerScope()
      : oldError(TIFFSetErrorHandler(tiffHandler)), oldWarning(TIFFSetWarningHandler(tiffSilent)) {
    tiffMessage.clear();
  }
  ~HandlerScope() {
    TIFFSetErrorHandler(oldError);
    TIFFSetWarningHandler(oldWarning);
  }
};

}  // namespace

namespace detail {
ImageHeader readTiffHeader(const fs::path& path) {
  const HandlerScope handlers;
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(path.c_str(), "r"));
  if (!tif)
    fail("{}: not a readable TIFF file ({})", path.string(),
         tiffMessage.empty() ? "open failed" : tiffMessage);
  uint32_t w = 0, h = 0;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
  if (w == 0 || h == 0) fail("{}: TIFF has no pixels", path.string());
  checkImageSize(path, w, h);
  checkDeclaredPixels(path, w, h);
  return {static_cast<int>(w), static_cast<int>(h)};
}
}  // namespace detail

Image readTiff(const fs::path& path, TiffInfo* info) {
  const HandlerScope scope;
  if (!fs::exists(path)) fail("{}: no such file", path.string());
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(path.c_str(), "r"));
  if (!tif)
    fail("{}: not a readable TIFF file ({})", path.string(),
         tiffMessage.empty() ? "open failed" : tiffMessage);
  uint32_t w = 0, h = 0;
  uint16_t spp = 1, bps = 8, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
  if (w == 0 || h == 0) fail("{}: TIFF has no pixels", path.string());
  checkImageSize(path, w, h);
  checkDeclaredPixels(path, w, h);
  if (spp < 1 || spp > 4)
    fail("{}: TIFF with {} samples per pixel (1 to 4 supported)", path.string(), spp);
  const bool isFloat = format == SAMPLEFORMAT_IEEEFP;
  if (isFloat ? bps != 32 : !((bps == 8 || bps == 16) && format == SAMPLEFORMAT_UINT))
    fail("{}: TIFF samples of {} bits, format {} (8/16-bit unsigned or 32-bit float supported)",
         path.string(), bps, format);
  if (info) *info = {bps, isFloat};
  Image img(static_cast<int>(w), static_cast<int>(h), spp);
  const double scale = isFloat ? 1.0 : 1.0 / (bps == 16 ? 65535.0 : 255.0);
  const int planes = planar == PLANARCONFIG_SEPARATE ? spp : 1;
  const int perPixel = planar == PLANARCONFIG_SEPARATE ? 1 : spp;
  auto store = [&](const unsigned char* buf, uint32_t x0, uint32_t y0, uint32_t bw, uint32_t bh,
                   uint32_t rowLen, int plane) {
    for (uint32_t y = 0; y < bh && y0 + y < h; ++y)
      for (uint32_t x = 0; x < bw && x0 + x < w; ++x)
        for (int c = 0; c < perPixel; ++c) {
          const size_t i = (static_cast<size_t>(y) * rowLen + x) * perPixel + c;
          double v;
          if (isFloat)
            v = reinterpret_cast<const float*>(buf)[i];
          else if (bps == 16)
            v = reinterpret_cast<const uint16_t*>(buf)[i];
          else
            v = buf[i];
          img.at(static_cast<int>(x0 + x), static_cast<int>(y0 + y), planes > 1 ? plane : c) =
              static_cast<float>(v * scale);
        }
  };
  if (TIFFIsTiled(tif.get())) {
    uint32_t tw = 0, th = 0;
    TIFFGetField(tif.get(), TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(tif.get(), TIFFTAG_TILELENGTH, &th);
    std::vector<unsigned char> buf(static_cast<size_t>(TIFFTileSize(tif.get())));
    for (int p = 0; p < planes; ++p)
      for (uint32_t y = 0; y < h; y += th)
        for (uint32_t x = 0; x < w; x += tw) {
          if (TIFFReadTile(tif.get(), buf.data(), x, y, 0, static_cast<uint16_t>(p)) < 0)
            fail("{}: damaged TIFF tile at ({}, {}): {}", path.string(), x, y, tiffMessage);
          store(buf.data(), x, y, tw, th, tw, p);
        }
  } else {
    std::vector<unsigned char> buf(static_cast<size_t>(TIFFScanlineSize(tif.get())));
    for (int p = 0; p < planes; ++p)
      for (uint32_t y = 0; y < h; ++y) {
        if (TIFFReadScanline(tif.get(), buf.data(), y, static_cast<uint16_t>(p)) < 0)
          fail("{}: damaged TIFF at row {}: {}", path.string(), y, tiffMessage);
        store(buf.data(), 0, y, w, 1, w, p);
      }
  }
  return img;
}

void writeTiff(const fs::path& path, const Image& image, int bitDepth) {
  if (bitDepth != 8 && bitDepth != 16 && bitDepth != 32)
    fail("{}: TIFF bit depth must be 8, 16 or 32 (float), got {}", path.string(), bitDepth);
  if (image.empty()) fail("{}: refusing to write an empty image", path.string());
  if (image.channels() > 4)
    fail("{}: TIFF here holds at most 4 channels, image has {}", path.string(), image.channels());
  AtomicOutput out(path);
  const HandlerScope scope;
  {
    std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpen(out.tempPath().c_str(), "w"));
    if (!tif) fail("{}: cannot write TIFF ({})", path.string(), tiffMessage);
    const int w = image.width(), h = image.height(), nc = image.channels();
    TIFFSetField(tif.get(), TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(w));
    TIFFSetField(tif.get(), TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(h));
    TIFFSetField(tif.get(), TIFFTAG_SAMPLESPERPIXEL, static_cast<uint16_t>(nc));
    TIFFSetField(tif.get(), TIFFTAG_BITSPERSAMPLE, static_cast<uint16_t>(bitDepth));
    TIFFSetField(tif.get(), TIFFTAG_SAMPLEFORMAT,
                 static_cast<uint16_t>(bitDepth == 32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT));
    TIFFSetField(tif.get(), TIFFTAG_PLANARCONFIG, static_cast<uint16_t>(PLANARCONFIG_CONTIG));
    TIFFSetField(tif.get(), TIFFTAG_PHOTOMETRIC,
                 static_cast<uint16_t>(nc >= 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK));
    TIFFSetField(tif.get(), TIFFTAG_COMPRESSION, static_cast<uint16_t>(COMPRESSION_ADOBE_DEFLATE));
    if (nc == 2 || nc == 4) {
      const uint16_t extra = EXTRASAMPLE_UNASSALPHA;
      TIFFSetField(tif.get(), TIFFTAG_EXTRASAMPLES, static_cast<uint16_t>(1), &extra);
    }
    TIFFSetField(tif.get(), TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif.get(), 0));
    const size_t bytes = static_cast<size_t>(bitDepth / 8);
    std::vector<unsigned char> row(static_cast<size_t>(w) * nc * bytes);
    const double maxValue = bitDepth == 16 ? 65535.0 : 255.0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < nc; ++c) {
          const size_t i = static_cast<size_t>(x) * nc + c;
          double v = image.at(x, y, c);
          if (!std::isfinite(v)) v = 0;
          if (bitDepth == 32) {
            reinterpret_cast<float*>(row.data())[i] = static_cast<float>(v);
          } else {
            const double q = std::round(std::clamp(v, 0.0, 1.0) * maxValue);
            if (bitDepth == 16)
              reinterpret_cast<uint16_t*>(row.data())[i] = static_cast<uint16_t>(q);
            else
              row[i] = static_cast<unsigned char>(q);
          }
        }
      if (TIFFWriteScanline(tif.get(), row.data(), static_cast<uint32_t>(y), 0) < 0)
        fail("{}: TIFF write failed at row {}: {}", path.string(), y, tiffMessage);
    }
  }
  out.commit();
}

}  // namespace luxfield
