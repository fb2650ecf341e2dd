// In-memory storage of the measured view images: float32 RGB, or the compact signed RGBE
// (4 bytes a pixel, like the paper's data sets). See docs/FORMAT.md for the encoding:
//
//   byte 0..2: mantissas |R|, |G|, |B| in 0..255
//   byte 3:    bit 7, 6, 5 = signs of R, G, B (1 = negative); bits 0..4 = exponent code e5
//   value_c = (sign_c ? -1 : 1) * mantissa_c * 2^(e5 + bias - 8);   e5 = 0 means black
//
// The exponent is shared (that of the largest |channel|), so every channel is exact to half a
// mantissa step: |decoded - value| <= max(|R|, |G|, |B|) / 255.5 of that pixel. The per-data-set
// bias puts the largest pixel at e5 = 30 (31 is kept for rounding up); pixels 2^30 times darker than it become 0.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>
#include "luxfield/image/color.h"

namespace luxfield {

enum class StorageKind { Float32, SignedRgbe };
std::string toString(StorageKind k);
StorageKind parseStorageKind(const std::string& s);  // "float32", "rgbe"


// Signed RGBE for one pixel with the given bias.
uint32_t encodeSignedRgbe(Color v, int bias);
Color decodeSignedRgbe(uint32_t code, int bias);
// The bias that puts a pixel of the given largest magnitude at the top exponent code.
int signedRgbeBias(double maxMagnitude);

// `pixels` RGB values, stored as chosen.
class PixelStore {
 public:
  PixelStore() = default;
  PixelStore(const std::vector<float>& rgb, StorageKind kind);  // rgb.size() = 3 * pixels

  StorageKind kind() const { return kind_; }
  size_t size() const { return count_; }
  size_t bytes() const { return kind_ == StorageKind::Float32 ? floats_.size() * 4 : codes_.size() * 4; }

  Color get(size_t i) const {
    if (kind_ == StorageKind::Float32) return {floats_[3 * i], floats_[3 * i + 1], floats_[3 * i + 2]};
    return decodeSignedRgbe(codes_[i], bias_);
  }
  // Only for float32 storage (direct access for bulk work).
  const float* floatData() const { return floats_.data(); }
  std::vector<float> toFloat() const;

 private:
  StorageKind kind_ = StorageKind::Float32;
  size_t count_ = 0;
  std::vector<float> floats_;
  std::vector<uint32_t> codes_;
  int bias_ = 0;
};

}  // namespace luxfield
