// A float32 image with any number of channels, stored interleaved, row 0 at the top
// (the convention of PNG and OpenEXR: pixel (x, y) has x to the right, y downwards).
// Values are linear; encodings (sRGB, 16-bit quantization) happen only at file edges.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace luxfield {

class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels, float fill = 0.0f);

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  size_t pixelCount() const { return static_cast<size_t>(width_) * static_cast<size_t>(height_); }
  bool empty() const { return pixelCount() == 0; }

  float& at(int x, int y, int c = 0) { return data_[index(x, y, c)]; }
  float at(int x, int y, int c = 0) const { return data_[index(x, y, c)]; }
  float* pixel(int x, int y) { return &data_[index(x, y, 0)]; }
  const float* pixel(int x, int y) const { return &data_[index(x, y, 0)]; }

  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  // Channel names as written to EXR: "Y" for 1 channel, "Y","A" for 2, "R","G","B" for 3,
  // "R","G","B","A" for 4, unless set explicitly.
  const std::vector<std::string>& channelNames() const { return names_; }
  void setChannelNames(std::vector<std::string> names);

  // Box-filtered downsampling by integer factors: each output pixel is the mean of
  // fx x fy input pixels (the width and height must be multiples of the factors).
  Image downsampleBox(int fx, int fy) const;

 private:
  size_t index(int x, int y, int c) const {
    return (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)) *
               static_cast<size_t>(channels_) +
           static_cast<size_t>(c);
  }
  int width_ = 0, height_ = 0, channels_ = 0;
  std::vector<float> data_;
  std::vector<std::string> names_;
};

std::vector<std::string> defaultChannelNames(int channels);

// The luminance Y of linear Rec. 709 / sRGB primaries (ITU-R BT.709), the one place its weights
// are written: every relative RMSE "of the luminance", the photometric exports' lumens and the
// tone mapping use it.
constexpr double luminance(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}
// Y of one pixel of `channels` channels: RGB (the first three), or the only channel itself.
inline double luminanceOf(const float* p, int channels) {
  return channels >= 3 ? luminance(p[0], p[1], p[2]) : p[0];
}
// Y of an RGB image as a one-channel image (an image of fewer channels: its first channel).
Image luminanceImage(const Image& img);

// The median of each 5 x 5 neighbourhood (clamped at the edges), per channel: the screen
// camera's filter against dark-current noise (setup B, the paper's section 5.2).
Image median5x5(const Image& src);

// Pictures for people: images side by side, `gap` pixels apart on a background of `background`,
// each multiplied by `scale` (one tone scale for a row of comparisons); all of one height and
// channel count.
Image sideBySide(const std::vector<Image>& images, int gap, float background = 1.0f,
                 double scale = 1.0);
// Every pixel repeated factor x factor times (nearest neighbour): coarse comparisons shown large.
Image enlargeNearest(const Image& img, int factor);

// sRGB transfer function (IEC 61966-2-1).
double srgbToLinear(double v);
double linearToSrgb(double v);

}  // namespace luxfield
