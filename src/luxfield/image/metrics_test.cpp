// The image metrics against values worked out by hand.
#include "luxfield/image/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/util/error.h"

namespace luxfield {
namespace {

TEST(ImageMetrics, CompareImagesGivesTheHandComputedFigures) {
  Image ref(2, 1, 1), a(2, 1, 1);
  ref.at(0, 0) = 3;
  ref.at(1, 0) = 4;  // ||ref|| = 5
  a.at(0, 0) = 3;
  a.at(1, 0) = 2;  // error 2 in one of two pixels: MSE 2
  const ImageComparison c = compareImages(a, ref);
  EXPECT_DOUBLE_EQ(c.relativeRmse, 2.0 / 5);
  EXPECT_DOUBLE_EQ(c.maxError, 2);
  EXPECT_DOUBLE_EQ(c.peak, 4);
  EXPECT_NEAR(c.psnr, 10 * std::log10(16.0 / 2), 1e-12);
  EXPECT_TRUE(std::isinf(compareImages(ref, ref).psnr));
  EXPECT_EQ(compareImages(ref, ref).relativeRmse, 0);
  EXPECT_TRUE(std::isinf(compareImages(ref, Image(2, 1, 1)).relativeRmse));
  EXPECT_THROW(compareImages(ref, Image(2, 1, 3)), Error);
}

TEST(ImageMetrics, RelativeDifferenceIsAgainstTheReference) {
  Image a(2, 1, 1), b(2, 1, 1), ref(2, 1, 1);
  a.at(0, 0) = 3;
  b.at(0, 0) = 1;
  ref.at(0, 0) = 4;
  ref.at(1, 0) = 3;  // ||ref|| = 5, ||a - b|| = 2
  EXPECT_DOUBLE_EQ(relativeDifferenceY(a, b, ref), 0.4);
  EXPECT_DOUBLE_EQ(relativeRmseY(a, ref), relativeDifferenceY(a, ref, ref));
  EXPECT_THROW(relativeDifferenceY(a, b, Image(3, 1, 1)), Error);
}

TEST(ImageMetrics, LuminanceIsRec709) {
  EXPECT_DOUBLE_EQ(luminance(1, 1, 1), 1);
  Image rgb(1, 1, 3);
  rgb.at(0, 0, 1) = 2;
  EXPECT_DOUBLE_EQ(relativeRmseY(Image(1, 1, 3), rgb), 1);
  EXPECT_NEAR(luminanceImage(rgb).at(0, 0), 2 * 0.7152, 1e-6);
}

TEST(ImageMetrics, Median5x5RemovesAnOutlierAndKeepsAnEdge) {
  Image img(9, 9, 1);
  for (int y = 0; y < 9; ++y)
    for (int x = 5; x < 9; ++x) img.at(x, y) = 1;  // an edge between columns 4 and 5
  img.at(2, 4) = 100;                                // a hot pixel
  const Image m = median5x5(img);
  EXPECT_EQ(m.at(2, 4), 0);
  EXPECT_EQ(m.at(4, 4), 0);
  EXPECT_EQ(m.at(5, 4), 1);
}

TEST(BeamBox, IsTheBoxAboveTheFractionOfThePeakAndTheBoxedErrorIgnoresTheRest) {
  Image truth(10, 8, 1);
  truth.pixel(3, 2)[0] = 100;
  truth.pixel(6, 5)[0] = 50;
  truth.pixel(0, 0)[0] = 1.5f;  // below 2 % of the peak
  const PixelBox box = beamBox(truth);
  EXPECT_EQ(box.x0, 3);
  EXPECT_EQ(box.y0, 2);
  EXPECT_EQ(box.x1, 7);
  EXPECT_EQ(box.y1, 6);
  EXPECT_TRUE(beamBox(Image(4, 4, 1)).empty());
  EXPECT_NEAR(luminanceShareOutside(truth, box), 1.5 / 151.5, 1e-9);
  Image a = truth;
  a.pixel(0, 0)[0] = 40;   // outside the box: counts on the whole image only
  a.pixel(3, 2)[0] = 110;  // inside: 10 of sqrt(100^2 + 50^2)
  EXPECT_NEAR(relativeRmseY(a, truth, box), 10 / std::sqrt(12500.0), 1e-9);
  EXPECT_GT(relativeRmseY(a, truth), 0.3);
  EXPECT_THROW(relativeRmseY(a, truth, PixelBox{0, 0, 11, 8}), Error);
  const Image inner = crop(a, box);
  EXPECT_EQ(inner.width(), 4);
  EXPECT_EQ(inner.height(), 4);
  EXPECT_EQ(inner.at(0, 0), 110);
  EXPECT_DOUBLE_EQ(relativeRmseY(inner, crop(truth, box)), relativeRmseY(a, truth, box));
  EXPECT_THROW(crop(a, PixelBox{2, 2, 2, 5}), Error);
}

}  // namespace
}  // namespace luxfield
