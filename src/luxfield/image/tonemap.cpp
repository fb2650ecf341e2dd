#include "luxfield/image/tonemap.h"

#include <algorithm>
#include <vector>

#include "luxfield/image/io.h"

namespace luxfield {

double toneMapScale(const Image& linear) {
  std::vector<float> lum;
  lum.reserve(linear.pixelCount());
  for (int y = 0; y < linear.height(); ++y)
    for (int x = 0; x < linear.width(); ++x) lum.push_back(static_cast<float>(luminanceOf(linear.pixel(x, y), linear.channels())));
  if (lum.empty()) return 1;
  const auto k = static_cast<size_t>(0.995 * static_cast<double>(lum.size() - 1));
  std::nth_element(lum.begin(), lum.begin() + static_cast<long>(k), lum.end());
  return lum[k] > 0 ? 1.0 / lum[k] : 1.0;
}

Image scaled(const Image& linear, double scale) {
  Image o(linear.width(), linear.height(), 3);
  for (int y = 0; y < linear.height(); ++y)
    for (int x = 0; x < linear.width(); ++x)
      for (int c = 0; c < 3; ++c)
        o.at(x, y, c) = static_cast<float>(std::max(0.0, scale * linear.at(x, y, linear.channels() >= 3 ? c : 0)));
  return o;
}

void writeToneMapped(const std::filesystem::path& png, const Image& linear, double scale) {
  writePng(png, scaled(linear, scale), {.bitDepth = 8, .srgbEncode = true});
}

}  // namespace luxfield
