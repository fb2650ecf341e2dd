// Image files: OpenEXR (float32, any channels), PNG (8 or 16 bit, grey/grey+alpha/RGB/RGBA,
// with the pHYs resolution chunk), TIFF (8/16-bit, float) and PFM (float32 grey or RGB). Every
// write is atomic. Every read validates sizes against the file and reports problems with the file
// name.
#pragma once

#include <filesystem>

#include "luxfield/image/image.h"

namespace luxfield {

struct PngWriteOptions {
  int bitDepth = 8;         // 8 or 16
  bool srgbEncode = false;  // apply the sRGB curve to linear values (for display images)
  double dpi = 0;           // > 0: record the resolution in the pHYs chunk (pixels per metre)
  int compression = -1;     // zlib level 0-9 (-1: zlib's default); 1 for noisy camera images
};

struct PngInfo {
  int bitDepth = 0;
  double dpiX = 0, dpiY = 0;  // from pHYs; 0 when absent
  bool hasPhys = false;
  uint32_t pixelsPerMetreX = 0, pixelsPerMetreY = 0;
};

// The largest image any reader decodes (pixels): 2^28, a 16384 x 16384 picture (1 GiB as grey
// float). Every reader checks the header's size against it before it allocates or decodes.
inline constexpr size_t kMaxImagePixels = size_t{1} << 28;
// Fails naming the file when width x height is not a size a reader may decode.
void checkImageSize(const std::filesystem::path& path, long long width, long long height);
// Fails when a header declares more pixels than its file can hold: every compression an image
// format uses (deflate, RLE, PIZ, B44, DWA) is bounded by deflate's 1032:1, so pixels of at least
// one byte each cannot exceed 2048 x the file's size (a few bytes of header declaring a huge
// image allocated and zeroed gigabytes before the reader found the data missing).
void checkDeclaredPixels(const std::filesystem::path& path, long long width, long long height);

// The size of an image from its header alone (PNG, TIFF, EXR or PFM by content), nothing decoded.
struct ImageHeader {
  int width = 0, height = 0;
};
ImageHeader readImageHeader(const std::filesystem::path& path);
// Walks an OpenEXR file's header before OpenEXR reads it: every attribute's declared size must
// fit in the file, and the data window must pass checkImageSize and checkDeclaredPixels
// (OpenEXR 3.1 allocates what a header declares, a string of gigabytes or an offset table of
// billions of lines, before it notices the file is short: found by fuzzing).
ImageHeader checkExrHeader(const std::filesystem::path& path);  // returns the data window's size

namespace detail {
ImageHeader readTiffHeader(const std::filesystem::path& path);
ImageHeader readExrHeader(const std::filesystem::path& path);
}  // namespace detail

void writeExr(const std::filesystem::path& path, const Image& image);
Image readExr(const std::filesystem::path& path);

void writePng(const std::filesystem::path& path, const Image& image,
              const PngWriteOptions& opt = {});
// Values are scaled to [0,1] (value / (2^bitDepth - 1)); no transfer function is undone.
Image readPng(const std::filesystem::path& path, PngInfo* info = nullptr);

// TIFF: 8/16-bit unsigned (values scaled to [0,1] as for PNG) or 32-bit float samples.
struct TiffInfo {
  int bitDepth = 0;
  bool isFloat = false;
};
Image readTiff(const std::filesystem::path& path, TiffInfo* info = nullptr);
void writeTiff(const std::filesystem::path& path, const Image& image,
               int bitDepth = 16);  // 8, 16, 32 (float)

void writePfm(const std::filesystem::path& path, const Image& image);
Image readPfm(const std::filesystem::path& path);

// By extension: .exr, .png (16-bit, values as they are: no transfer curve), .pfm; reading also
// .tif/.tiff.
void writeImage(const std::filesystem::path& path, const Image& image);
Image readImage(const std::filesystem::path& path);

}  // namespace luxfield
