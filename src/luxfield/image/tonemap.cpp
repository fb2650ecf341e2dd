#include "luxfield/image/tonemap.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "luxfield/image/io.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {

namespace {

// Every pixel's luminance, in order.
std::vector<float> pixelLuminances(const Image& linear) {
  std::vector<float> lum;
  lum.reserve(linear.pixelCount());
  for (int y = 0; y < linear.height(); ++y)
    for (int x = 0; x < linear.width(); ++x)
      lum.push_back(static_cast<float>(luminanceOf(linear.pixel(x, y), linear.channels())));
  return lum;
}

}  // namespace

double toneMapScale(const Image& linear) {
  std::vector<float> lum = pixelLuminances(linear);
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
        o.at(x, y, c) = static_cast<float>(
            std::max(0.0, scale * linear.at(x, y, linear.channels() >= 3 ? c : 0)));
  return o;
}

void writeToneMapped(const std::filesystem::path& png, const Image& linear, double scale) {
  writePng(png, scaled(linear, scale), {.bitDepth = 8, .srgbEncode = true});
}

constexpr EnumNames<ToneCurve, 2> kToneCurveNames{
    "tone curve", {{{ToneCurve::Filmic, "filmic"}, {ToneCurve::Clip, "clip"}}}};
ToneCurve parseToneCurve(const std::string& s) { return kToneCurveNames.parse(s); }
std::string toString(ToneCurve t) { return kToneCurveNames.name(t); }

double litExposureScale(const Image& linear) {
  const std::vector<float> lum = pixelLuminances(linear);
  if (lum.empty()) return 1;
  std::vector<float> sorted = lum;
  const auto k = static_cast<size_t>(0.999 * static_cast<double>(sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
  const double high = sorted[k];
  if (!(high > 0)) return 1;
  double logSum = 0;
  size_t n = 0;
  for (float v : lum)
    if (v >= 0.01 * high) {
      logSum += std::log(static_cast<double>(v));
      ++n;
    }
  return 0.18 / std::exp(logSum / static_cast<double>(n));
}

double filmicCurve(double x) {
  if (!(x > 0)) return 0;
  return std::min(1.0, x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14));
}

Image renderPreview(const Image& linear, ToneCurve curve, double stops) {
  const bool automatic = std::isnan(stops);
  if (curve == ToneCurve::Clip)
    return scaled(linear, automatic ? toneMapScale(linear) : std::exp2(stops));
  Image o = scaled(linear, automatic ? litExposureScale(linear) : std::exp2(stops));
  for (int y = 0; y < o.height(); ++y)
    for (int x = 0; x < o.width(); ++x)
      for (int c = 0; c < 3; ++c) o.at(x, y, c) = static_cast<float>(filmicCurve(o.at(x, y, c)));
  return o;
}

Image signedDifferenceMap(const Image& a, const Image& b, double level, double range) {
  if (a.width() != b.width() || a.height() != b.height())
    fail("difference map: the pictures differ in size ({}x{} and {}x{})", a.width(), a.height(),
         b.width(), b.height());
  Image o(a.width(), a.height(), 3);
  const double scale = level > 0 && range > 0 ? 1 / (level * range) : 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const double t = std::clamp(
          (luminanceOf(a.pixel(x, y), a.channels()) - luminanceOf(b.pixel(x, y), b.channels())) *
              scale,
          -1.0, 1.0);
      const double m = std::abs(t);
      // 0 -> black, 0.5 -> red (blue), 1 -> yellow (cyan).
      const double hi = std::clamp(2 * m, 0.0, 1.0), lo = std::clamp(2 * m - 1, 0.0, 1.0);
      float* p = o.pixel(x, y);
      if (t >= 0) {
        p[0] = static_cast<float>(hi);
        p[1] = static_cast<float>(0.85 * lo);
        p[2] = 0;
      } else {
        p[0] = 0;
        p[1] = static_cast<float>(0.3 * hi + 0.6 * lo);
        p[2] = static_cast<float>(hi);
      }
    }
  return o;
}

void writeRenderPreview(const std::filesystem::path& png, const Image& linear, ToneCurve curve,
                        double stops) {
  writePng(png, renderPreview(linear, curve, stops), {.bitDepth = 8, .srgbEncode = true});
}

}  // namespace luxfield
