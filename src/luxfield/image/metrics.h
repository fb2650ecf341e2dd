// Comparing images: the relative RMSE, PSNR and maximum error `luxfield compare` prints, and the
// relative RMSE of the luminance (optionally over a box) that every accuracy figure of the
// project is (docs/ACCURACY.md).
#pragma once

#include <vector>

#include "luxfield/image/image.h"

namespace luxfield {

// Every channel of `a` against the reference `ref` (same size and channels).
struct ImageComparison {
  double relativeRmse = 0;  // ||a - ref|| / ||ref|| (infinite when ref is 0 and a is not)
  double psnr = 0;          // 10 log10(peak^2 / MSE), peak = max |ref| (infinite for equal images)
  double maxError = 0;      // max |a - ref|
  double peak = 0;          // max |ref|
};
ImageComparison compareImages(const Image& a, const Image& ref);

// The error picture: |Y(a) - Y(truth)| / max Y(truth) per pixel, 0 to `fullScale` mapped
// black -> blue -> red -> yellow -> white (RGB, for a PNG).
Image errorMap(const Image& a, const Image& truth, double fullScale = 0.25);

// ||Y(a) - Y(b)|| / ||Y(b)||, Y the luminance of RGB (the one channel otherwise).
double relativeRmseY(const Image& a, const Image& b);

// Pixels [x0, x1) x [y0, y1) of an image.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
};
// The beam of a picture: the smallest box of the pixels whose luminance is above `fraction` of
// the peak (the rule that sizes the evaluation planes); empty for a black picture.
PixelBox beamBox(const Image& img, double fraction = 0.02);
// relativeRmseY over the pixels of `box` only.
double relativeRmseY(const Image& a, const Image& b, const PixelBox& box);
// ||Y(a) - Y(b)|| / ||Y(reference)||: the difference two changes make, relative to the truth.
double relativeDifferenceY(const Image& a, const Image& b, const Image& reference);
// The pixels of `box` as an image of their own.
Image crop(const Image& img, const PixelBox& box);
// The share of the picture's luminance outside `box` (0 for a black picture).
double luminanceShareOutside(const Image& img, const PixelBox& box);

// The noise of a render measured the way the showcase is judged (docs/SCENE.md, `render --seeds
// 2`): the frame cut into `cols` x `rows` regions (the cloister benchmark's 16 x 9), each region's
// mean luminance in two renders that differ only in their seeds, and their relative difference
// |a - b| / ((a + b) / 2) over the regions holding at least `litShare` of the brightest region's
// light (dark regions have no light to be wrong about).
struct RegionNoise {
  int regions = 0;    // lit regions counted
  double median = 0;  // of their relative differences
  double worst = 0;
  int worstColumn = -1, worstRow = -1;
};
RegionNoise regionNoise(const Image& a, const Image& b, int cols = 16, int rows = 9,
                        double litShare = 0.05);

// Per region (cols x rows, row-major from the top), the mean luminance of an image.
std::vector<double> regionMeans(const Image& img, int cols, int rows);

}  // namespace luxfield
