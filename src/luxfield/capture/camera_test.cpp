// The capture camera's homography.
#include "luxfield/capture/camera.h"

#include <gtest/gtest.h>

#include "luxfield/util/error.h"

namespace luxfield {

TEST(HomographyTest, FourPointsGiveTheExactMap) {
  Homography H;
  H.H << 1.2, 0.1, 30, -0.05, 0.9, 12, 1e-4, -2e-4, 1;
  std::vector<Vec2> from = {{0, 0}, {100, 0}, {100, 80}, {0, 80}}, to;
  for (Vec2 p : from) to.push_back(H.apply(p));
  const Homography fit = fitHomography(from, to);
  for (Vec2 p : {Vec2{50, 40}, Vec2{-20, 130}, Vec2{77, 3}}) {
    EXPECT_NEAR(fit.apply(p).x, H.apply(p).x, 1e-8);
    EXPECT_NEAR(fit.apply(p).y, H.apply(p).y, 1e-8);
  }
  EXPECT_THROW(fitHomography({{0, 0}, {1, 0}, {2, 0}, {0, 1}}, to), Error);  // three on a line
  EXPECT_THROW(fitHomography({{0, 0}, {1, 0}, {2, 0}}, {{0, 0}, {1, 0}, {2, 0}}), Error);
}

}  // namespace luxfield
