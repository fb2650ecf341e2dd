// Heavy statistical checks of the luminaire models (label `statistical`, `make test-all`).
#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/luminaire/groundtruth.h"

namespace luxfield {

class ModelsConverged : public ::testing::TestWithParam<const char*> {};

TEST_P(ModelsConverged, ForwardAndBackwardProjectionsAgreeToThreePercent) {
  const auto lum = makeLuminaire(GetParam());
  const ExitRegion ex = lum->exitRegion();
  ProjectionSpec p;
  p.distance = 0.5;
  p.width = p.height = 0.03 + 0.5 * std::tan(ex.maxAngle);
  p.resX = p.resY = 16;
  GroundTruthSpec b;
  b.plane = p;
  b.method = GroundTruthMethod::Backward;
  b.targetRelativeRmse = 0.003;
  b.maxSamplesPerPixel = 1 << 18;
  GroundTruthSpec f = b;
  f.method = GroundTruthMethod::Forward;
  f.maxPhotons = int64_t{1} << 27;
  const Image back = projectLuminaire(*lum, b).irradiance,
              fwd = projectLuminaire(*lum, f).irradiance;
  double num = 0, den = 0;
  for (size_t i = 1; i < back.data().size(); i += 3) {
    num += std::abs(back.data()[i] - fwd.data()[i]);
    den += fwd.data()[i];
  }
  EXPECT_LT(num / den, 0.03) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(All, ModelsConverged,
                         ::testing::Values("slide-projector", "maglite", "led-flashlight",
                                           "bike-light"));

}  // namespace luxfield
