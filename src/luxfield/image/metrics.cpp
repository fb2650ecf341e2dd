#include "luxfield/image/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "luxfield/util/error.h"

namespace luxfield {

ImageComparison compareImages(const Image& a, const Image& ref) {
  if (a.width() != ref.width() || a.height() != ref.height() || a.channels() != ref.channels())
    fail("comparing a {}x{}x{} image with a {}x{}x{} one", a.width(), a.height(), a.channels(),
         ref.width(), ref.height(), ref.channels());
  double diff2 = 0, ref2 = 0;
  ImageComparison c;
  for (size_t i = 0; i < a.data().size(); ++i) {
    const double e = static_cast<double>(a.data()[i]) - ref.data()[i];
    diff2 += e * e;
    ref2 += static_cast<double>(ref.data()[i]) * ref.data()[i];
    c.maxError = std::max(c.maxError, std::abs(e));
    c.peak = std::max(c.peak, static_cast<double>(std::abs(ref.data()[i])));
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double n = static_cast<double>(std::max<size_t>(1, a.data().size()));
  c.relativeRmse = ref2 > 0 ? std::sqrt(diff2 / ref2) : (diff2 > 0 ? kInf : 0);
  const double mse = diff2 / n;
  c.psnr = mse > 0 ? 10 * std::log10(c.peak * c.peak / mse) : kInf;
  return c;
}

double relativeRmseY(const Image& a, const Image& b) {
  return relativeRmseY(a, b, {0, 0, b.width(), b.height()});
}

namespace {

// ||Y(a) - Y(b)|| / ||Y(ref)|| over `box`.
double relativeNormY(const Image& a, const Image& b, const Image& ref, const PixelBox& box) {
  if (a.width() != b.width() || a.height() != b.height() || ref.width() != b.width() ||
      ref.height() != b.height())
    fail("comparing images of different sizes");
  if (box.x0 < 0 || box.y0 < 0 || box.x1 > b.width() || box.y1 > b.height())
    fail("comparison box outside the image");
  double num = 0, den = 0;
  for (int y = box.y0; y < box.y1; ++y)
    for (int x = box.x0; x < box.x1; ++x) {
      const double ya = luminanceOf(a.pixel(x, y), a.channels()),
                   yb = luminanceOf(b.pixel(x, y), b.channels());
      const double yr = luminanceOf(ref.pixel(x, y), ref.channels());
      num += (ya - yb) * (ya - yb);
      den += yr * yr;
    }
  return den > 0 ? std::sqrt(num / den) : 0;
}

}  // namespace

double relativeRmseY(const Image& a, const Image& b, const PixelBox& box) {
  return relativeNormY(a, b, b, box);
}

double relativeDifferenceY(const Image& a, const Image& b, const Image& reference) {
  return relativeNormY(a, b, reference, {0, 0, reference.width(), reference.height()});
}

double luminanceShareOutside(const Image& img, const PixelBox& box) {
  double inside = 0, all = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const double l = luminanceOf(img.pixel(x, y), img.channels());
      all += l;
      if (x >= box.x0 && x < box.x1 && y >= box.y0 && y < box.y1) inside += l;
    }
  return all > 0 ? 1 - inside / all : 0;
}

PixelBox beamBox(const Image& img, double fraction) {
  double peak = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      peak = std::max(peak, luminanceOf(img.pixel(x, y), img.channels()));
  PixelBox box{img.width(), img.height(), 0, 0};
  if (!(peak > 0)) return {};
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (luminanceOf(img.pixel(x, y), img.channels()) > fraction * peak) {
        box.x0 = std::min(box.x0, x);
        box.y0 = std::min(box.y0, y);
        box.x1 = std::max(box.x1, x + 1);
        box.y1 = std::max(box.y1, y + 1);
      }
  return box;
}

Image crop(const Image& img, const PixelBox& box) {
  if (box.empty() || box.x0 < 0 || box.y0 < 0 || box.x1 > img.width() || box.y1 > img.height())
    fail("crop box [{}, {}) x [{}, {}) is not inside the {}x{} image", box.x0, box.x1, box.y0,
         box.y1, img.width(), img.height());
  Image out(box.x1 - box.x0, box.y1 - box.y0, img.channels());
  for (int y = box.y0; y < box.y1; ++y)
    for (int x = box.x0; x < box.x1; ++x)
      for (int c = 0; c < img.channels(); ++c) out.at(x - box.x0, y - box.y0, c) = img.at(x, y, c);
  return out;
}

std::vector<double> regionMeans(const Image& img, int cols, int rows) {
  if (cols < 1 || rows < 1 || cols > img.width() || rows > img.height())
    fail("regions: {} x {} regions do not fit a {}x{} image", cols, rows, img.width(),
         img.height());
  std::vector<double> sum(static_cast<size_t>(cols) * rows, 0.0);
  std::vector<int64_t> count(sum.size(), 0);
  for (int y = 0; y < img.height(); ++y) {
    const int r = static_cast<int>(static_cast<int64_t>(y) * rows / img.height());
    for (int x = 0; x < img.width(); ++x) {
      const size_t i = static_cast<size_t>(r) * cols +
                       static_cast<size_t>(static_cast<int64_t>(x) * cols / img.width());
      sum[i] += luminanceOf(img.pixel(x, y), img.channels());
      ++count[i];
    }
  }
  for (size_t i = 0; i < sum.size(); ++i) sum[i] /= static_cast<double>(count[i]);
  return sum;
}

RegionNoise regionNoise(const Image& a, const Image& b, int cols, int rows, double litShare) {
  if (a.width() != b.width() || a.height() != b.height())
    fail("regions: the two renders differ in size ({}x{} and {}x{})", a.width(), a.height(),
         b.width(), b.height());
  const std::vector<double> ma = regionMeans(a, cols, rows), mb = regionMeans(b, cols, rows);
  double peak = 0;
  for (size_t i = 0; i < ma.size(); ++i) peak = std::max(peak, 0.5 * (ma[i] + mb[i]));
  RegionNoise n;
  if (!(peak > 0)) return n;
  std::vector<double> d;
  for (size_t i = 0; i < ma.size(); ++i) {
    const double mean = 0.5 * (ma[i] + mb[i]);
    if (!(mean >= litShare * peak)) continue;
    const double e = std::abs(ma[i] - mb[i]) / mean;
    if (e > n.worst || d.empty()) {
      n.worst = e;
      n.worstColumn = static_cast<int>(i % static_cast<size_t>(cols));
      n.worstRow = static_cast<int>(i / static_cast<size_t>(cols));
    }
    d.push_back(e);
  }
  n.regions = static_cast<int>(d.size());
  std::sort(d.begin(), d.end());
  const size_t h = d.size() / 2;
  n.median = d.size() % 2 ? d[h] : 0.5 * (d[h - 1] + d[h]);
  return n;
}

Image errorMap(const Image& a, const Image& truth, double fullScale) {
  double peak = 0;
  for (int y = 0; y < truth.height(); ++y)
    for (int x = 0; x < truth.width(); ++x)
      peak = std::max(peak, luminanceOf(truth.pixel(x, y), truth.channels()));
  Image o(a.width(), a.height(), 3);
  const double stops[5][3] = {
      {0, 0, 0}, {0.1, 0.2, 0.9}, {0.9, 0.1, 0.1}, {1, 0.85, 0.1}, {1, 1, 1}};
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const double e = peak > 0 ? std::abs(luminanceOf(a.pixel(x, y), a.channels()) -
                                           luminanceOf(truth.pixel(x, y), truth.channels())) /
                                      peak
                                : 0;
      const double t = std::clamp(e / fullScale, 0.0, 1.0) * 4;
      const int i = std::min(3, static_cast<int>(t));
      const double f = t - i;
      for (int c = 0; c < 3; ++c)
        o.at(x, y, c) = static_cast<float>((1 - f) * stops[i][c] + f * stops[i + 1][c]);
    }
  return o;
}

}  // namespace luxfield
