#include "luxfield/image/image.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"

namespace luxfield {

std::vector<std::string> defaultChannelNames(int channels) {
  switch (channels) {
    case 1:
      return {"Y"};
    case 2:
      return {"Y", "A"};
    case 3:
      return {"R", "G", "B"};
    case 4:
      return {"R", "G", "B", "A"};
    default: {
      std::vector<std::string> n;
      for (int c = 0; c < channels; ++c) n.push_back(fmt::format("C{}", c));
      return n;
    }
  }
}

Image::Image(int width, int height, int channels, float fill)
    : width_(width), height_(height), channels_(channels) {
  if (width < 0 || height < 0 || channels < 1)
    fail("invalid image size {}x{} with {} channels", width, height, channels);
  data_.assign(pixelCount() * static_cast<size_t>(channels), fill);
  names_ = defaultChannelNames(channels);
}

void Image::setChannelNames(std::vector<std::string> names) {
  LUXFIELD_CHECK(static_cast<int>(names.size()) == channels_);
  names_ = std::move(names);
}

Image Image::downsampleBox(int fx, int fy) const {
  if (fx < 1 || fy < 1 || width_ % fx != 0 || height_ % fy != 0)
    fail("cannot box-downsample a {}x{} image by {}x{}: not a divisor", width_, height_, fx, fy);
  Image out(width_ / fx, height_ / fy, channels_);
  out.names_ = names_;
  const double norm = 1.0 / (fx * fy);
  for (int y = 0; y < out.height_; ++y)
    for (int x = 0; x < out.width_; ++x)
      for (int c = 0; c < channels_; ++c) {
        double sum = 0;
        for (int j = 0; j < fy; ++j)
          for (int i = 0; i < fx; ++i) sum += at(x * fx + i, y * fy + j, c);
        out.at(x, y, c) = static_cast<float>(sum * norm);
      }
  return out;
}

double srgbToLinear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double linearToSrgb(double v) {
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

Image luminanceImage(const Image& img) {
  Image y(img.width(), img.height(), 1);
  for (int r = 0; r < img.height(); ++r)
    for (int c = 0; c < img.width(); ++c)
      y.at(c, r, 0) = static_cast<float>(luminanceOf(img.pixel(c, r), img.channels()));
  return y;
}

Image median5x5(const Image& src) {
  Image out(src.width(), src.height(), src.channels());
  const int W = src.width(), H = src.height();
  parallelFor(0, H, [&](int64_t yy) {
    const int y = static_cast<int>(yy);
    float window[25];
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < src.channels(); ++c) {
        int k = 0;
        for (int dy = -2; dy <= 2; ++dy)
          for (int dx = -2; dx <= 2; ++dx)
            window[k++] = src.at(std::clamp(x + dx, 0, W - 1), std::clamp(y + dy, 0, H - 1), c);
        std::nth_element(window, window + 12, window + 25);
        out.at(x, y, c) = window[12];
      }
  });
  return out;
}

Image sideBySide(const std::vector<Image>& images, int gap, float background, double scale) {
  if (images.empty()) return Image();
  const int h = images.front().height(), c = images.front().channels();
  int w = -gap;
  for (const Image& img : images) {
    if (img.height() != h || img.channels() != c)
      fail("side by side: images of {} rows and {} channels, got {} and {}", h, c, img.height(),
           img.channels());
    w += img.width() + gap;
  }
  Image row(w, h, c, background);
  int x0 = 0;
  for (const Image& img : images) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < img.width(); ++x)
        for (int k = 0; k < c; ++k)
          row.at(x0 + x, y, k) = static_cast<float>(scale * img.at(x, y, k));
    x0 += img.width() + gap;
  }
  return row;
}

Image enlargeNearest(const Image& img, int factor) {
  if (factor < 1) fail("enlarge: factor {} is below 1", factor);
  Image big(img.width() * factor, img.height() * factor, img.channels(), 0.0f);
  for (int y = 0; y < big.height(); ++y)
    for (int x = 0; x < big.width(); ++x)
      for (int k = 0; k < img.channels(); ++k) big.at(x, y, k) = img.at(x / factor, y / factor, k);
  return big;
}

}  // namespace luxfield
