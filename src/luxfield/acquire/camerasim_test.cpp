// The camera simulator's Setup B camera: its mapping inverts, and rectification from clicked
// reference points recovers it.
#include "luxfield/acquire/camerasim.h"

#include <gtest/gtest.h>

#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {

TEST(ScreenMappingTest, RectificationPutsKnownScreenPointsWithinAFractionOfAPixel) {
  LightFieldGeometry g;
  g.W = g.H = 300;
  g.ds = g.dt = 4e-3;  // the paper's 1.2 m screen
  CameraSimSpec cam;
  cam.k1 = -0.08;
  cam.k2 = 0.02;
  cam.tilt = 0.12;
  const ScreenMapping truth = simulatedScreenMapping(g, cam, 2000, 2000);
  // The undistortion inverts the distortion everywhere in the frame.
  for (double x = 0; x <= 2000; x += 250)
    for (double y = 0; y <= 2000; y += 250) {
      const Vec2 p{x, y};
      const Vec2 back = truth.intrinsics.distort(truth.intrinsics.undistort(p));
      ASSERT_NEAR(back.x, x, 1e-6);
      ASSERT_NEAR(back.y, y, 1e-6);
    }
  // Reference points clicked with 0.1 px of error; four corners and a 3 x 3 grid.
  Rng rng(5);
  for (int layout = 0; layout < 2; ++layout) {
    std::vector<Vec2> screen, image;
    const int n = layout == 0 ? 1 : 2;
    for (int b = 0; b <= n; ++b)
      for (int a = 0; a <= n; ++a) {
        const Vec2 P{1.2 * a / n, 1.2 * b / n};
        screen.push_back(P);
        image.push_back(truth.toImage(P) +
                        Vec2{0.1 * (rng.uniform() - 0.5), 0.1 * (rng.uniform() - 0.5)});
      }
    const ScreenMapping fit = fitScreenMapping(truth.intrinsics, image, screen);
    EXPECT_LT(fit.rmsResidual, 0.1);
    double worst = 0;
    for (int i = 0; i < 200; ++i) {
      const Vec2 P{1.2 * rng.uniform(), 1.2 * rng.uniform()};
      const Vec2 d = fit.toImage(P) - truth.toImage(P);
      worst = std::max(worst, std::hypot(d.x, d.y));
      const Vec2 back = fit.toScreen(truth.toImage(P)) - P;  // metres; one pixel is ~0.7 mm here
      ASSERT_LT(std::hypot(back.x, back.y), 0.25 * 1.2 / 1700);
    }
    EXPECT_LT(worst, 0.1) << "layout " << layout;
  }
  // Degenerate reference points are an error.
  EXPECT_THROW(fitScreenMapping(truth.intrinsics, {{0, 0}, {1, 1}, {2, 2}, {3, 3}},
                                {{0, 0}, {1, 1}, {2, 2}, {3, 3}}),
               Error);
}

}  // namespace luxfield
