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

namespace luxfield {

// Nearly collinear points still give a well-conditioned linear system (a lens's distortion bends
// a line of points a little), but a map that squeezes the window onto a line: refused, naming
// which points, as are repeated ones; points that spread in both directions are not.
TEST(HomographyTest, PointsMustSpreadInBothDirections) {
  const std::vector<Vec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<Vec2> bent = {
      {0, 0}, {100, 100.4}, {200, 200}, {300, 300.3}};  // 0.4 px off a line
  try {
    (void)fitHomography(square, bent, "screen", "image");
    ADD_FAILURE() << "a window mapped onto a line was fitted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the image points are degenerate"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(fitHomography(square, {{0, 0}, {0, 0}, {10, 10}, {0, 10}}),
               Error);  // a repeated point
  // Five reference points on a line, and five that are a grid's corners and centre.
  EXPECT_THROW(fitHomography({{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}},
                             {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}}),
               Error);
  const std::vector<Vec2> five = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}};
  EXPECT_NO_THROW(fitHomography(five, five));
}

// The radial model r (1 + k1 r^2 + k2 r^4) folds where its derivative 1 + 3 k1 r^2 + 5 k2 r^4
// reaches 0; inside the image that maps two radii to one pixel.
TEST(IntrinsicsTest, ALensModelThatFoldsInsideTheImageIsRefused) {
  Intrinsics k;
  k.focal = 100;
  k.cx = k.cy = 50;
  k.k1 = -0.06;
  k.k2 = 0.015;
  EXPECT_NO_THROW(k.checkInvertible(100, 100));  // a mild barrel lens
  // Folds at r = 1 / sqrt(-3 k1) = 0.577 focal lengths, whose image is 2/3 of it: 38.5 px from
  // the centre: inside a 100 x 100 image (its corners 70.7 px away), outside a 50 x 50 one (35.4).
  k.k1 = -1;
  k.k2 = 0;
  EXPECT_THROW(k.checkInvertible(100, 100), Error);
  k.cx = k.cy = 25;
  EXPECT_NO_THROW(k.checkInvertible(50, 50));
}

}  // namespace luxfield

namespace luxfield {

// Setup B's rectification: reference points photographed through a known lens (a tilted plane
// seen by a pinhole, then radial distortion) give a mapping that takes every screen point to its
// pixel and back, and undistort inverts distort.
TEST(ScreenMappingTest, TakesTheScreenToItsPixelAndBack) {
  Intrinsics K;
  K.focal = 1800;
  K.cx = 1000;
  K.cy = 980;
  K.k1 = -0.06;
  K.k2 = 0.015;
  Homography truth;  // screen metres -> normalised camera coordinates (a tilted view)
  truth.H << 0.55, 0.02, -0.32, -0.01, 0.57, -0.31, 0.03, -0.04, 1;
  const auto photograph = [&](Vec2 s) { return K.distort(truth.apply(s)); };
  std::vector<Vec2> screen, image;
  for (double x : {0.0, 0.4, 0.8, 1.2})
    for (double y : {0.0, 0.6, 1.2}) {
      screen.push_back({x, y});
      image.push_back(photograph({x, y}));
    }
  const ScreenMapping map = fitScreenMapping(K, image, screen);
  EXPECT_LT(map.rmsResidual, 1e-6);
  for (Vec2 s : {Vec2{0.1, 0.1}, Vec2{0.6, 0.6}, Vec2{1.15, 0.05}, Vec2{0.3, 1.1}}) {
    const Vec2 p = map.toImage(s), expected = photograph(s);
    EXPECT_NEAR(p.x, expected.x, 1e-6);
    EXPECT_NEAR(p.y, expected.y, 1e-6);
    const Vec2 back = map.toScreen(p);
    EXPECT_NEAR(back.x, s.x, 1e-9);
    EXPECT_NEAR(back.y, s.y, 1e-9);
    const Vec2 n = K.undistort(p), ideal = truth.apply(s);
    EXPECT_NEAR(n.x, ideal.x, 1e-9);
    EXPECT_NEAR(n.y, ideal.y, 1e-9);
  }
}

}  // namespace luxfield
