// The image metrics against values worked out by hand.
#include "luxfield/image/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/image/tonemap.h"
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
  img.at(2, 4) = 100;                              // a hot pixel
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

// regionNoise: the relative difference of two renders' region means, over the lit regions only.
TEST(RegionNoise, ComparesTheLitRegionsMeansAndNamesTheWorst) {
  Image a(32, 18, 1, 1.0f), b(32, 18, 1, 1.0f);  // 16 x 9 regions of 2 x 2 pixels
  for (int y = 0; y < 18; ++y)
    for (int x = 0; x < 32; ++x)
      if (x >= 16) a.pixel(x, y)[0] = b.pixel(x, y)[0] = 0.01f;  // the right half dark: below 5 %
  // One region 10 % apart ((1.1 - 1) / 1.05), one 2 % apart in a pixel of four (0.08 / 4).
  for (int y = 4; y < 6; ++y)
    for (int x = 2; x < 4; ++x) a.pixel(x, y)[0] = 1.1f;
  a.pixel(10, 10)[0] = 1.08f;
  const RegionNoise n = regionNoise(a, b);
  EXPECT_EQ(n.regions, 72);
  EXPECT_NEAR(n.worst, 0.1 / 1.05, 1e-6);
  EXPECT_EQ(n.worstColumn, 1);
  EXPECT_EQ(n.worstRow, 2);
  EXPECT_DOUBLE_EQ(n.median, 0);
  // Every lit region apart by 2 %: the median is 2 %.
  Image c = b;
  for (int y = 0; y < 18; ++y)
    for (int x = 0; x < 16; ++x) c.pixel(x, y)[0] = 1.02f;
  EXPECT_NEAR(regionNoise(c, b).median, 0.02 / 1.01, 1e-6);
  EXPECT_THROW(regionNoise(a, Image(8, 8, 1)), Error);
  EXPECT_EQ(regionNoise(Image(32, 18, 1), Image(32, 18, 1)).regions, 0);  // black: nothing lit
}

// The renders' tone curve: the ACES fit, exposure from the lit pixels, the PNG only.
TEST(ToneCurve, FilmicKeepsHighlightsAndExposesTheLitPixels) {
  EXPECT_EQ(filmicCurve(0), 0);
  EXPECT_NEAR(filmicCurve(0.18), 0.18 * (2.51 * 0.18 + 0.03) / (0.18 * (2.43 * 0.18 + 0.59) + 0.14),
              1e-12);
  // Monotone, with a shoulder: 10 x mid grey is still below white, and highlights stay apart.
  double last = 0;
  for (double x = 0.01; x < 7; x *= 1.2) {  // white from x = 7.24 (40 x mid grey) on
    EXPECT_GT(filmicCurve(x), last);
    last = filmicCurve(x);
  }
  EXPECT_LT(filmicCurve(1.8), 0.95);
  EXPECT_GT(filmicCurve(4.5) - filmicCurve(1.8), 0.03);
  // A dark frame with a lit patch: the exposure comes from the patch (its log-average to 0.18),
  // not from the black around it.
  Image img(20, 20, 3, 0.0f);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = (x + y) % 2 ? 2.0f : 8.0f;
  EXPECT_NEAR(litExposureScale(img), 0.18 / 4.0, 1e-6);  // geometric mean of 2 and 8
  const Image shown = renderPreview(img, ToneCurve::Filmic, std::nan(""));
  EXPECT_NEAR(shown.at(1, 0, 0), filmicCurve(2 * 0.18 / 4), 1e-6);
  EXPECT_EQ(shown.at(15, 15, 0), 0);
  // Given stops, exposure is 2^stops; clip keeps the projections' rule.
  EXPECT_NEAR(renderPreview(img, ToneCurve::Filmic, -3).at(0, 0, 1), filmicCurve(8.0 / 8), 1e-6);
  EXPECT_NEAR(renderPreview(img, ToneCurve::Clip, -4).at(0, 0, 1), 0.5, 1e-6);
  EXPECT_EQ(parseToneCurve("clip"), ToneCurve::Clip);
  EXPECT_THROW(parseToneCurve("aces"), Error);
}

}  // namespace
// The error picture: black where a matches the truth, white at the full scale (25 % of the
// truth's brightest pixel) and beyond, red at half of it.
TEST(ImageMetrics, ErrorMapRunsFromBlackToWhite) {
  Image truth(3, 1, 1, 1.0f), a = truth;
  a.at(1, 0, 0) = 1.125f;  // 12.5 % of the peak: half the scale
  a.at(2, 0, 0) = 0.5f;    // 50 %: beyond it
  const Image m = errorMap(a, truth);
  ASSERT_EQ(m.channels(), 3);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(m.at(0, 0, c), 0.0f);
  EXPECT_FLOAT_EQ(m.at(1, 0, 0), 0.9f);
  EXPECT_FLOAT_EQ(m.at(1, 0, 1), 0.1f);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(m.at(2, 0, c), 1.0f);
}

TEST(ImageCompose, SideBySideScalesEachAndLeavesTheGap) {
  Image a(2, 2, 3, 1.0f), b(3, 2, 3, 2.0f);
  const Image row = sideBySide({a, b}, 1, 0.5f, 0.25);
  ASSERT_EQ(row.width(), 6);
  ASSERT_EQ(row.height(), 2);
  EXPECT_FLOAT_EQ(row.at(1, 1, 0), 0.25f);
  EXPECT_FLOAT_EQ(row.at(2, 0, 2), 0.5f);  // the gap's background, not scaled
  EXPECT_FLOAT_EQ(row.at(5, 1, 1), 0.5f);
  EXPECT_THROW(sideBySide({a, Image(2, 3, 3)}, 1), Error);
}

TEST(ImageCompose, EnlargeNearestRepeatsEveryPixel) {
  Image a(2, 1, 1);
  a.at(0, 0, 0) = 1;
  a.at(1, 0, 0) = 2;
  const Image big = enlargeNearest(a, 3);
  ASSERT_EQ(big.width(), 6);
  ASSERT_EQ(big.height(), 3);
  EXPECT_FLOAT_EQ(big.at(2, 2, 0), 1.0f);
  EXPECT_FLOAT_EQ(big.at(3, 0, 0), 2.0f);
  EXPECT_THROW(enlargeNearest(a, 0), Error);
}

}  // namespace luxfield
