// Printable slides: the positive/negative split recombines to the dual, the PNG files have the
// right size, bit depth and pHYs, and recombine within 16-bit quantization.
#include "luxfield/basis/filters.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield {

TEST(Filters, SplitRecombinesToTheDual) {
  const BasisPair pair = makeBasisPair("bellq");
  const FilterSlides s = makeFilterSlides(pair, {.dualWidth = 0.01, .dpi = 1016});
  ASSERT_EQ(s.side, 400);  // 10 mm at 1016 dpi
  EXPECT_DOUBLE_EQ(s.gridStep, 0.0025);
  // Scale factors: the extremes of the 2D dual (peak^2 and peak * lowest for a separable dual,
  // up to pixel averaging).
  const double peak = pair.dual.phiDual.maxValue(), lowest = pair.dual.phiDual.minValue();
  EXPECT_NEAR(s.scalePositive, peak * peak, 1e-3);
  EXPECT_NEAR(s.scaleNegative, -peak * lowest, 1e-3);
  const double q = 0.5 / 65535;  // half a 16-bit step
  double maxPos = 0, maxNeg = 0;
  for (int r = 0; r < s.side; ++r)
    for (int c = 0; c < s.side; ++c) {
      const double tp = s.positive.at(c, r), tn = s.negative.at(c, r), ideal = s.ideal.at(c, r);
      ASSERT_GE(tp, 0);
      ASSERT_LE(tp, 1);
      ASSERT_GE(tn, 0);
      ASSERT_LE(tn, 1);
      ASSERT_TRUE(tp == 0 || tn == 0);  // a pixel is in one part only
      maxPos = std::max(maxPos, tp);
      maxNeg = std::max(maxNeg, tn);
      const double recombined = combineMeasurements(tp, tn, s.scalePositive, s.scaleNegative);
      ASSERT_NEAR(recombined, ideal, q * std::max(s.scalePositive, s.scaleNegative) + 1e-6);
    }
  EXPECT_EQ(maxPos, 1.0);  // each slide uses its full range
  EXPECT_EQ(maxNeg, 1.0);
  // Pixel (c, r) holds the average of phiDual(x) phiDual(y) over its area: check one exactly.
  const int c = 123, r = 45;
  const double w = 4.0 / s.side;
  auto avg = [&](int i) { return pair.dual.phiDual.integral(-2 + i * w, -2 + (i + 1) * w) / w; };
  EXPECT_NEAR(s.ideal.at(c, r), avg(c) * avg(s.side - 1 - r), 1e-6);
  EXPECT_LT(s.errors.integralError, 1e-5);
  EXPECT_LT(s.errors.biorthogonality, 1e-4);
}

TEST(Filters, FilmQuantizationCostsAccuracyAndIsReported) {
  const BasisPair pair = makeBasisPair("bellq");
  const FilterSlides exact = makeFilterSlides(pair, {.dualWidth = 0.01, .dpi = 1016});
  const FilterSlides film = makeFilterSlides(
      pair, {.dualWidth = 0.01, .dpi = 1016, .filmDensityRange = 50000, .filmLevels = 256});
  EXPECT_GT(film.errors.maxAbs, 10 * exact.errors.maxAbs);
  EXPECT_LT(film.errors.relativeToPeak, 0.05);
  // Film never reaches full opacity: the darkest transmittance is 1/50000.
  double darkest = 1;
  for (float v : film.positive.data()) darkest = std::min(darkest, static_cast<double>(v));
  EXPECT_NEAR(darkest, 1.0 / 50000, 1.0 / 65535);
}

TEST(Filters, BadOptionsFail) {
  const BasisPair pair = makeBasisPair("bellq");
  EXPECT_THROW(makeFilterSlides(pair, {.dualWidth = -0.01}), Error);
  EXPECT_THROW(makeFilterSlides(pair, {.dualWidth = 0.03, .dpi = 0}), Error);
  EXPECT_THROW(makeFilterSlides(pair, {.dualWidth = 0.03, .dpi = 1}), Error);     // 1 pixel
  EXPECT_THROW(makeFilterSlides(pair, {.dualWidth = 0.5, .dpi = 10000}), Error);  // too large
}

TEST(Filters, FolderHoldsPrintReadySlides) {
  const fs::path dir =
      fs::temp_directory_path() / ("luxfield_filters_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const BasisPair pair = makeBasisPair("bellq");
  const FilterSlides s = makeFilterSlides(pair, {.dualWidth = 0.03, .dpi = 1016});
  writeFilterFolder(dir, pair, s);
  PngInfo pi, ni;
  const Image pos = readPng(dir / "dual_positive.png", &pi);
  const Image neg = readPng(dir / "dual_negative.png", &ni);
  for (const auto& [img, info] : {std::pair{&pos, &pi}, std::pair{&neg, &ni}}) {
    EXPECT_EQ(img->width(), 1200);  // round(30 mm x 1016 / 25.4 mm)
    EXPECT_EQ(img->height(), 1200);
    EXPECT_EQ(img->channels(), 1);
    EXPECT_EQ(info->bitDepth, 16);
    ASSERT_TRUE(info->hasPhys);
    EXPECT_EQ(info->pixelsPerMetreX, 40000u);
    EXPECT_EQ(info->pixelsPerMetreY, 40000u);
  }
  const nlohmann::json j = nlohmann::json::parse(readTextFile(dir / "filters.json"));
  const double sp = j["slides"]["positive"]["scale"], sn = j["slides"]["negative"]["scale"];
  EXPECT_EQ(j["pixels"], 1200);
  EXPECT_DOUBLE_EQ(j["gridStep"].get<double>(), 0.0075);
  const double tolerance = 0.5 / 65535 * std::max(sp, sn) + 1e-6;
  double worst = 0;
  for (int r = 0; r < 1200; ++r)
    for (int c = 0; c < 1200; ++c)
      worst = std::max(worst, std::abs(sp * pos.at(c, r) - sn * neg.at(c, r) - s.ideal.at(c, r)));
  EXPECT_LE(worst, tolerance);
  const Image ideal = readExr(dir / "dual_ideal.exr");
  EXPECT_EQ(ideal.data(), s.ideal.data());
  fs::remove_all(dir);
}

}  // namespace luxfield
