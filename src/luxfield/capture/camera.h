// The camera of a real capture (Setup B): a pinhole with radial distortion, and the homography
// from the screen plane to its undistorted image.
//
// Pixel coordinates: x to the right, y downwards, (0, 0) the top-left corner of the top-left
// pixel, so pixel (i, j) has its centre at (i + 0.5, j + 0.5). The lens maps a point with
// normalised undistorted coordinates (x, y) (camera frame, z forward) to the pixel
//   r^2 = x^2 + y^2,  (xd, yd) = (1 + k1 r^2 + k2 r^4) (x, y),  pixel = f (xd, yd) + (cx, cy)
// (Brown's radial model as OpenCV and most calibration toolboxes report it).
#pragma once

#include <Eigen/Dense>

#include <vector>

#include "luxfield/image/image.h"
#include "luxfield/util/math.h"

namespace luxfield {

// A typical camera's response (the camera simulator's, and a known curve for the tests of
// response recovery): code / 255 = f(x), x = electrons / full well (a gamma curve with a
// linear toe and a soft shoulder, like a consumer camera's JPEG curve).
double simulatedResponse(double x);
// Its inverse: x for code / 255 = y (bisection).
double inverseSimulatedResponse(double y);

struct Intrinsics {
  double focal = 1000;    // pixels
  double cx = 0, cy = 0;  // principal point, pixels
  double k1 = 0, k2 = 0;  // radial distortion

  // Normalised undistorted coordinates -> distorted pixel.
  Vec2 distort(Vec2 normalised) const;
  // Distorted pixel -> normalised undistorted coordinates (Newton iteration on the radius).
  // Fails for a pixel outside the range where the model is invertible.
  Vec2 undistort(Vec2 pixel) const;
  // Fails when the model folds (is not invertible) somewhere inside a width x height image.
  void checkInvertible(int width, int height) const;
  // The pixel without distortion: f (x, y) + (cx, cy), and back.
  Vec2 toIdealPixel(Vec2 normalised) const {
    return {focal * normalised.x + cx, focal * normalised.y + cy};
  }
  Vec2 fromIdealPixel(Vec2 p) const { return {(p.x - cx) / focal, (p.y - cy) / focal}; }
  // cos^4 of the angle between the ray through a normalised point and the optical axis: the
  // natural vignetting of a lens focused at a plane.
  static double cos4(Vec2 normalised) {
    const double c2 = 1 / (1 + normalised.x * normalised.x + normalised.y * normalised.y);
    return c2 * c2;
  }
};

// A plane-to-plane projective map (3 x 3, defined up to scale).
struct Homography {
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  Vec2 apply(Vec2 p) const;
  Homography inverse() const { return {H.inverse()}; }
};

// Direct linear transform with Hartley's normalisation, from four or more correspondences
// from[i] -> to[i] (least squares for more than four). Fails when the points are degenerate
// (three of four on a line, coincident points).
// fromName, toName: what the points are, for the message when they are degenerate.
Homography fitHomography(const std::vector<Vec2>& from, const std::vector<Vec2>& to,
                         const char* fromName = "source", const char* toName = "target");

// Bilinear interpolation of an image at a continuous pixel position (pixel centres at + 0.5);
// outside the image: false.
bool sampleBilinear(const Image& img, Vec2 pixel, float* out);

// The camera's view of the screen (Setup B): from the window's metres to distorted pixels,
// fitted from the reference points (undistorted first, then a least-squares homography).
struct ScreenMapping {
  Intrinsics intrinsics;
  Homography screenToIdeal;              // screen metres -> undistorted pixels
  Vec2 toImage(Vec2 screen) const;       // screen metres -> distorted pixel
  Vec2 toScreen(Vec2 imagePixel) const;  // distorted pixel -> screen metres
  Vec2 normalised(Vec2 screen) const;    // screen metres -> normalised camera coordinates
  double rmsResidual = 0;                // pixels, over the reference points
};
ScreenMapping fitScreenMapping(const Intrinsics& K, const std::vector<Vec2>& imagePoints,
                               const std::vector<Vec2>& screenPoints);

}  // namespace luxfield
