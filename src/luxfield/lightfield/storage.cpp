#include "luxfield/lightfield/storage.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {

constexpr EnumNames<StorageKind, 4> kStorageNames{"storage",
                                                  {{{StorageKind::Float32, "float32"},
                                                    {StorageKind::Half, "half"},
                                                    {StorageKind::SignedRgbe, "rgbe"},
                                                    {StorageKind::Half, "auto"}}}};
std::string toString(StorageKind k) { return kStorageNames.name(k); }
StorageKind parseStorageKind(const std::string& s) { return kStorageNames.parse(s); }

double storageErrorBound(StorageKind k) {
  switch (k) {
    case StorageKind::Float32:
      return 0x1p-24;
    case StorageKind::Half:
      return 0x1p-11;
    case StorageKind::SignedRgbe:
      return 1.0 / 511;
  }
  return 1;
}

uint16_t floatToHalf(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const uint32_t sign = (bits >> 16) & 0x8000u;
  bits &= 0x7fffffffu;
  if (!(std::abs(x) < 65520.0f)) fail("half: value {} is outside the half range", x);
  if (bits <
      0x38800000u) {  // below 2^-14: a subnormal half, m 2^-24 (m = 1024 is the smallest normal)
    const auto m = static_cast<uint32_t>(std::nearbyint(std::abs(x) * 0x1p24f));
    return static_cast<uint16_t>(sign | m);
  }
  uint32_t h = bits - 0x38000000u;            // exponent rebiased from 127 to 15
  h = (h + 0xfffu + ((h >> 13) & 1u)) >> 13;  // round the mantissa to 10 bits, to nearest even
  return static_cast<uint16_t>(sign | h);
}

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
  if (code < 1) return 0;  // more than 2^30 below the data set's maximum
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
    floats_ = Buffer<float>::copyOf(rgb);
    return;
  }
  double maxAbs = 0;
  for (float v : rgb) maxAbs = std::max(maxAbs, std::abs(static_cast<double>(v)));
  if (kind == StorageKind::Half) {
    int e = 0;
    if (maxAbs > 0 && std::isfinite(maxAbs))
      std::frexp(maxAbs, &e);  // maxAbs = f 2^e, f in [0.5, 1)
    const int bias = maxAbs > 0 && std::isfinite(maxAbs) ? e - 15 : 0;  // the largest at f 2^15
    halfScale_ = std::ldexp(1.0, bias);
    const double inverse = std::ldexp(1.0, -bias);
    halves_.allocate(rgb.size());
    for (size_t i = 0; i < rgb.size(); ++i) {
      if (!std::isfinite(rgb[i])) fail("half storage: coefficient {} is {}", i / 3, rgb[i]);
      halves_[i] = floatToHalf(static_cast<float>(rgb[i] * inverse));
    }
    return;
  }
  bias_ = signedRgbeBias(maxAbs);
  codes_.allocate(count_);
  for (size_t i = 0; i < count_; ++i)
    codes_[i] = encodeSignedRgbe({rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]}, bias_);
}

PixelStore& PixelStore::operator=(const PixelStore& o) {
  if (this == &o) return *this;
  kind_ = o.kind_;
  count_ = o.count_;
  floats_ = Buffer<float>::copyOf(o.floats_);
  halves_ = Buffer<uint16_t>::copyOf(o.halves_);
  codes_ = Buffer<uint32_t>::copyOf(o.codes_);
  halfScale_ = o.halfScale_;
  bias_ = o.bias_;
  return *this;
}

std::vector<float> PixelStore::toFloat() const {
  if (kind_ == StorageKind::Float32) return {floats_.begin(), floats_.end()};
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
