#include "luxfield/process/hdr.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/capture/camera.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

// A camera with a known, clearly nonlinear response: the camera simulator's (a gamma curve with
// a linear toe and a soft shoulder), codes 0..255.
double inverseResponse(double code) { return inverseSimulatedResponse(code / 255); }

struct Scene {
  Image radiance;  // true, 3 channels
  std::vector<Shot> shots;
};

// A scene whose radiance spans `range` (log-uniform over pixels, with per-channel tints),
// photographed at the given relative exposures with shot and read noise, 8 bits.
Scene makeScene(int W, int H, double range, const std::vector<double>& exposures, uint64_t seed,
                double noise = 1) {
  Scene s;
  s.radiance = Image(W, H, 3);
  Rng rng(seed);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const double t = (y * W + x + rng.uniform()) / (W * H);
      const double L = std::pow(range, t) / range;  // in (1 / range, 1]
      for (int c = 0; c < 3; ++c)
        s.radiance.at(x, y, c) = static_cast<float>(L * (0.85 + 0.075 * c));
    }
  const double fullWell = 60000;
  for (double X : exposures) {
    Shot shot{Image(W, H, 3), X};
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        for (int c = 0; c < 3; ++c) {
          double e = s.radiance.at(x, y, c) * X * fullWell;  // electrons
          e += noise * std::sqrt(e + 25) * rng.normal();
          shot.codes.at(x, y, c) =
              static_cast<float>(std::round(255 * simulatedResponse(e / fullWell)));
        }
    s.shots.push_back(std::move(shot));
  }
  return s;
}

TEST(Hdr, DebevecMalikAndRobertsonRecoverAKnownResponse) {
  const Scene s = makeScene(200, 150, 2000, {0.002, 0.0093, 0.05, 0.21, 1.0}, 3);
  for (int method = 0; method < 2; ++method) {
    const ResponseCurve r =
        method == 0 ? recoverResponseDebevec(s.shots) : recoverResponseRobertson(s.shots);
    const double norm = inverseResponse(128);
    double worst = 0;
    // Codes below 24 are dominated by shot and read noise in every exposure.
    for (int z = 24; z <= (method == 0 ? 247 : 240); ++z)
      for (int c = 0; c < 3; ++c) {
        const double truth = inverseResponse(z) / norm;
        worst = std::max(worst, std::abs(r.value(z, c) / truth - 1));
      }
    EXPECT_LT(worst, method == 0 ? 0.04 : 0.10) << r.method;
    for (int z = 1; z < 256; ++z)
      EXPECT_GT(r.value(z, 1), r.value(z - 1, 1)) << "monotone, " << r.method;
  }
}

TEST(Hdr, MergeIsWithinNoiseOfTheTruthOver1To50000) {
  const double range = 100000;
  const std::vector<double> X = {1.0 / 1024, 1.0 / 128, 1.0 / 16, 0.5, 4.0, 32.0, 256.0};
  const Scene s = makeScene(400, 250, range, X, 7);
  const ResponseCurve r = recoverResponseDebevec(s.shots);
  MergeStats stats;
  const Image hdr = mergeHdr(s.shots, r, {}, {}, &stats);
  EXPECT_EQ(stats.saturatedEverywhere, 0u);
  // The response is normalised to 1 at code 128: one scale factor for the whole image, taken
  // from the middle of the range.
  const double norm = inverseResponse(128) * 60000 / 60000;
  // Relative error per decade of radiance: mean (bias) and RMS, against the truth.
  // Decades of radiance from the brightest value down to 1:50,000 of it.
  for (double lo = 1.0 / 50000; lo < 1; lo *= 10) {
    double bias = 0, rms = 0;
    int n = 0;
    for (int y = 0; y < hdr.height(); ++y)
      for (int x = 0; x < hdr.width(); ++x) {
        const double truth = s.radiance.at(x, y, 1);
        if (truth < lo || truth >= lo * 10) continue;
        const double e = hdr.at(x, y, 1) * norm / truth - 1;
        bias += e;
        rms += e * e;
        ++n;
      }
    ASSERT_GT(n, 100);
    bias /= n;
    rms = std::sqrt(rms / n);
    EXPECT_LT(std::abs(bias), 0.04) << "decade from " << lo;
    EXPECT_LT(rms, 0.08) << "decade from " << lo;
  }
}

TEST(Hdr, DarkFramesAreSubtractedAndLinearInputsMergeByExposure) {
  // Linear 16-bit-like inputs: value = E X + dark, saturating at 1.
  const int W = 64, H = 32;
  Image truth(W, H, 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c)
        truth.at(x, y, c) = static_cast<float>(std::pow(10.0, -4 + 4.0 * x / W));
  std::vector<Shot> shots;
  std::vector<Image> darkImgs;
  for (double X : {0.5, 8.0, 128.0}) {
    Shot s{Image(W, H, 3), X};
    Image dark(W, H, 3, static_cast<float>(0.002 * X / 128 + 0.001));
    for (size_t i = 0; i < s.codes.data().size(); ++i)
      s.codes.data()[i] = std::min(1.0f, static_cast<float>(truth.data()[i] * X) + dark.data()[i]);
    shots.push_back(std::move(s));
    darkImgs.push_back(std::move(dark));
  }
  std::vector<const Image*> darks;
  for (const Image& d : darkImgs) darks.push_back(&d);
  const ResponseCurve linear;
  const Image hdr =
      mergeHdr(shots, linear, darks, {.underexposed = -1, .saturated = 0.99, .linearInputs = true});
  for (size_t i = 0; i < hdr.data().size(); ++i)
    ASSERT_NEAR(hdr.data()[i] / truth.data()[i], 1.0, 1e-4);
  // Without the dark frames the darkest pixels are far too bright.
  const Image biased =
      mergeHdr(shots, linear, {}, {.underexposed = -1, .saturated = 0.99, .linearInputs = true});
  EXPECT_GT(biased.at(0, 0, 0) / truth.at(0, 0, 0), 1.2);
}

// The black level anchors a curve: no light reads 0, code 128 reads 1, the shape between kept;
// a second anchoring changes nothing; a curve file round-trips and a damaged one names its key.
TEST(Hdr, AResponseAnchoredAtTheBlackLevelReadsZeroThereAndOneAtTheMiddle) {
  ResponseCurve r;
  r.method = "debevec";
  for (int z = 0; z < 256; ++z)
    r.linear.push_back({0.01 + z / 128.0, 0.02 + std::pow(z / 128.0, 2), 0.5 + z / 64.0});
  ResponseCurve a = r;
  anchorAtBlack(a, 16);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(a.value(16, c), 0, 1e-12);
    EXPECT_NEAR(a.value(128, c), 1, 1e-12);
    // Affine in the original: (R(z) - R(16)) / (R(128) - R(16)).
    const double R200 = r.value(200, c), R16 = r.value(16, c), R128 = r.value(128, c);
    EXPECT_NEAR(a.value(200, c), (R200 - R16) / (R128 - R16), 1e-12);
    EXPECT_LT(a.value(4, c), 0);  // noise below the black level reads negative
  }
  ResponseCurve twice = a;
  anchorAtBlack(twice, 16);
  for (int z = 0; z < 256; ++z) EXPECT_NEAR(twice.value(z, 1), a.value(z, 1), 1e-12);
  // A fractional black level interpolates between codes.
  ResponseCurve half = r;
  anchorAtBlack(half, 16.5);
  EXPECT_NEAR(half.value(16, 0),
              -0.5 * (a.value(17, 0) - a.value(16, 0)) / (1 - 0.5 * a.value(17, 0)), 1e-9);
  // Linear inputs: the raw value of no light is subtracted.
  ResponseCurve lin;
  anchorAtBlack(lin, 0.03);
  EXPECT_NEAR(lin.value(0.53, 0), 0.5, 1e-12);
  EXPECT_THROW(anchorAtBlack(r, 200), Error);
  EXPECT_THROW(anchorAtBlack(r, -1), Error);

  const fs::path file =
      fs::temp_directory_path() / ("luxfield_response_" + std::to_string(::getpid()) + ".json");
  writeTextFileAtomic(file, responseToJson(a).dump());
  const ResponseCurve back = readResponseFile(file);
  EXPECT_EQ(back.method, "debevec");
  for (int z = 0; z < 256; ++z) EXPECT_EQ(back.value(z, 2), a.value(z, 2));
  nlohmann::json j = responseToJson(a);
  j["linear"][100][1] = -5.0;
  writeTextFileAtomic(file, j.dump());
  try {
    (void)readResponseFile(file);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("linear[100]"), std::string::npos) << e.what();
  }
  fs::remove(file);
}

TEST(Hdr, BadInputFailsClearly) {
  Shot a{Image(8, 8, 3, 10), 1}, b{Image(8, 4, 3, 10), 2};
  EXPECT_THROW(recoverResponseDebevec({a}), Error);
  EXPECT_THROW(recoverResponseDebevec({a, b}), Error);
  Shot c{Image(8, 8, 3, 1000), 2};
  EXPECT_THROW(recoverResponseRobertson({a, c}), Error);  // not 8-bit
  Shot d{Image(8, 8, 3, 10), 0};
  EXPECT_THROW(recoverResponseDebevec({a, d}), Error);
}

}  // namespace
}  // namespace luxfield
