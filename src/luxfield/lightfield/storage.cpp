#include "luxfield/lightfield/storage.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {

constexpr EnumNames<StorageKind, 2> kStorageNames{
    "storage", {{{StorageKind::Float32, "float32"}, {StorageKind::SignedRgbe, "rgbe"}}}};
std::string toString(StorageKind k) { return kStorageNames.name(k); }
StorageKind parseStorageKind(const std::string& s) { return kStorageNames.parse(s); }

int signedRgbeBias(double maxMagnitude) {
  if (!(maxMagnitude > 0) || !std::isfinite(maxMagnitude)) return 0;
  int e = 0;
  std::frexp(maxMagnitude, &e);  // maxMagnitude = f 2^e, f in [0.5, 1)
  return e + 1 - 31;             // leave one code of headroom for rounding up
}

uint32_t encodeSignedRgbe(Color v, int bias) {
  const float c[3] = {static_cast<float>(v.r), static_cast<float>(v.g), static_cast<float>(v.b)};
  double maxAbs = 0;
  for (float x : c) maxAbs = std::max(maxAbs, std::abs(static_cast<double>(x)));
  if (!(maxAbs > 0) || !std::isfinite(maxAbs)) return 0;
  int e = 0;
  std::frexp(maxAbs, &e);
  unsigned m[3];
  for (int attempt = 0; attempt < 2; ++attempt) {
    const double scale = std::ldexp(1.0, 8 - e);
    bool overflow = false;
    for (int i = 0; i < 3; ++i) {
      m[i] = static_cast<unsigned>(std::lround(std::abs(static_cast<double>(c[i])) * scale));
      overflow |= m[i] > 255;
    }
    if (!overflow) break;
    ++e;  // the largest channel rounded up to 256
  }
  const int code = e - bias;
  if (code < 1) return 0;                     // more than 2^30 below the data set's maximum
  if (code > 31) fail("signed RGBE: value {} exceeds the range of bias {}", maxAbs, bias);
  uint32_t out = m[0] | (m[1] << 8) | (m[2] << 16);
  uint32_t top = static_cast<uint32_t>(code);
  if (c[0] < 0 && m[0] > 0) top |= 0x80;
  if (c[1] < 0 && m[1] > 0) top |= 0x40;
  if (c[2] < 0 && m[2] > 0) top |= 0x20;
  return out | (top << 24);
}

Color decodeSignedRgbe(uint32_t code, int bias) {
  const uint32_t top = code >> 24;
  const int e5 = static_cast<int>(top & 31);
  if (e5 == 0) return {};
  const double scale = std::ldexp(1.0, e5 + bias - 8);
  auto ch = [&](int i, uint32_t signBit) {
    const double v = static_cast<double>((code >> (8 * i)) & 0xff) * scale;
    return static_cast<float>((top & signBit) ? -v : v);
  };
  return {ch(0, 0x80), ch(1, 0x40), ch(2, 0x20)};
}

PixelStore::PixelStore(const std::vector<float>& rgb, StorageKind kind)
    : kind_(kind), count_(rgb.size() / 3) {
  LUXFIELD_CHECK(rgb.size() % 3 == 0);
  if (kind == StorageKind::Float32) {
    floats_ = rgb;
    return;
  }
  double maxAbs = 0;
  for (float v : rgb) maxAbs = std::max(maxAbs, std::abs(static_cast<double>(v)));
  bias_ = signedRgbeBias(maxAbs);
  codes_.resize(count_);
  for (size_t i = 0; i < count_; ++i) codes_[i] = encodeSignedRgbe({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]}, bias_);
}

std::vector<float> PixelStore::toFloat() const {
  if (kind_ == StorageKind::Float32) return floats_;
  std::vector<float> out(3 * count_);
  for (size_t i = 0; i < count_; ++i) {
    const Color v = get(i);
    out[3 * i] = static_cast<float>(v.r);
    out[3 * i + 1] = static_cast<float>(v.g);
    out[3 * i + 2] = static_cast<float>(v.b);
  }
  return out;
}

}  // namespace luxfield
