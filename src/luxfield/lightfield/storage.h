// In-memory storage of the measured view images: float32 RGB (12 bytes a pixel), half RGB
// (6 bytes) or the compact signed RGBE (4 bytes a pixel, like the paper's data sets).
//
// Half: IEEE binary16 per channel times 2^bias, the bias chosen per data set so that its largest
// |value| sits at 2^15 (below the half range's 65504). Every value is within 2^-11 of itself
// (0.049 %) down to 2^-29 of the largest, below that within 2^-39 of the largest: every
// coefficient within 0.05 % of the peak. That is the default (`auto`).
//
// Signed RGBE (see docs/FORMAT.md for the encoding):
//
//   byte 0..2: mantissas |R|, |G|, |B| in 0..255
//   byte 3:    bit 7, 6, 5 = signs of R, G, B (1 = negative); bits 0..4 = exponent code e5
//   value_c = (sign_c ? -1 : 1) * mantissa_c * 2^(e5 + bias - 8);   e5 = 0 means black
//
// The exponent is shared (that of the largest |channel|), so every channel is exact to half a
// mantissa step: |decoded - value| <= max(|R|, |G|, |B|) / 255.5 of that pixel. The per-data-set
// bias puts the largest pixel at e5 = 30 (31 is kept for rounding up); pixels 2^30 times darker
// than it become 0.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <vector>
#include "luxfield/image/color.h"
#include "luxfield/util/buffer.h"

namespace luxfield {

enum class StorageKind { Float32, Half, SignedRgbe };
std::string toString(StorageKind k);
// "float32", "half", "rgbe", or "auto": the most compact form whose error stays below 0.1 % of
// the peak (half; signed RGBE errs by up to 0.2 % of the peak).
StorageKind parseStorageKind(const std::string& s);
// The largest |stored - value| over all coefficients, relative to the largest |value|, that the
// storage guarantees (float32: 2^-24; half: 2^-11; signed RGBE: 1/511).
double storageErrorBound(StorageKind k);

// IEEE binary16, rounded to nearest even; |x| must be below 65520.
uint16_t floatToHalf(float x);
inline float halfToFloat(uint16_t h) {
  // Shifted into a float's exponent and mantissa, then rebiased by 2^112: exact for normal and
  // subnormal halves alike.
  const float f = std::bit_cast<float>(static_cast<uint32_t>(h & 0x7fffu) << 13) * 0x1p112f;
  return (h & 0x8000u) ? -f : f;
}

// Signed RGBE for one pixel with the given bias.
uint32_t encodeSignedRgbe(Color v, int bias);
Color decodeSignedRgbe(uint32_t code, int bias);
// The bias that puts a pixel of the given largest magnitude at the top exponent code.
int signedRgbeBias(double maxMagnitude);

// `pixels` RGB values, stored as chosen.
class PixelStore {
 public:
  PixelStore() = default;
  PixelStore(const PixelStore& o) { *this = o; }
  PixelStore& operator=(const PixelStore& o);
  PixelStore(PixelStore&&) noexcept = default;
  PixelStore& operator=(PixelStore&&) noexcept = default;
  PixelStore(const std::vector<float>& rgb, StorageKind kind);  // rgb.size() = 3 * pixels

  StorageKind kind() const { return kind_; }
  size_t size() const { return count_; }
  size_t bytes() const { return floats_.size() * 4 + halves_.size() * 2 + codes_.size() * 4; }

  Color get(size_t i) const {
    if (kind_ == StorageKind::Float32)
      return {floats_[3 * i], floats_[3 * i + 1], floats_[3 * i + 2]};
    if (kind_ == StorageKind::Half) {
      const uint16_t* h = &halves_[3 * i];
      return {halfToFloat(h[0]) * halfScale_, halfToFloat(h[1]) * halfScale_,
              halfToFloat(h[2]) * halfScale_};
    }
    return decodeSignedRgbe(codes_[i], bias_);
  }
  // The address of pixel i's data (for prefetching).
  const void* address(size_t i) const {
    if (kind_ == StorageKind::Float32) return &floats_[3 * i];
    if (kind_ == StorageKind::Half) return &halves_[3 * i];
    return &codes_[i];
  }
  // Only for float32 storage (direct access for bulk work).
  const float* floatData() const { return floats_.data(); }
  // Only for half storage: the halves (3 a pixel) and the scale they are multiplied by.
  const uint16_t* halfData() const { return halves_.data(); }
  double halfScale() const { return halfScale_; }
  std::vector<float> toFloat() const;

 private:
  StorageKind kind_ = StorageKind::Float32;
  size_t count_ = 0;
  // Buffers: huge pages for the large ones (random reads by the emission sampler).
  Buffer<float> floats_;
  Buffer<uint16_t> halves_;
  double halfScale_ = 1;  // 2^bias
  Buffer<uint32_t> codes_;
  int bias_ = 0;
};

}  // namespace luxfield
