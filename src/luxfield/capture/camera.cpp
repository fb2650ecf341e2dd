#include "luxfield/capture/camera.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

#include "luxfield/util/error.h"

namespace luxfield {

double simulatedResponse(double x) {
  x = std::clamp(x, 0.0, 1.0);
  const double g = x < 0.002 ? std::pow(0.002, 1 / 2.2) * x / 0.002 : std::pow(x, 1 / 2.2);
  return g * (1.15 - 0.15 * g);
}

double inverseSimulatedResponse(double y) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (simulatedResponse(mid) < y ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Vec2 Intrinsics::distort(Vec2 n) const {
  const double r2 = n.x * n.x + n.y * n.y;
  const double f = 1 + k1 * r2 + k2 * r2 * r2;
  return {focal * f * n.x + cx, focal * f * n.y + cy};
}

Vec2 Intrinsics::undistort(Vec2 pixel) const {
  const Vec2 d = fromIdealPixel(pixel);
  const double rd = std::sqrt(d.x * d.x + d.y * d.y);
  if (rd == 0 || (k1 == 0 && k2 == 0)) return d;
  // Solve r (1 + k1 r^2 + k2 r^4) = rd for r by Newton from r = rd.
  double r = rd;
  for (int it = 0; it < 50; ++it) {
    const double r2 = r * r;
    const double g = r * (1 + k1 * r2 + k2 * r2 * r2) - rd;
    const double dg = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2;
    if (!(dg > 1e-6))
      fail(
          "camera: pixel ({:.1f}, {:.1f}) is outside the range where the distortion (k1 {}, k2 {}) "
          "is invertible",
          pixel.x, pixel.y, k1, k2);
    const double step = g / dg;
    r -= step;
    if (std::abs(step) < 1e-15 * (1 + r)) break;
  }
  return d * (r / rd);
}

void Intrinsics::checkInvertible(int width, int height) const {
  if (k1 == 0 && k2 == 0) return;
  double farthest = 0;  // the distorted normalised radius of the image's farthest corner
  for (const Vec2 c :
       {Vec2{0, 0}, Vec2{static_cast<double>(width), 0}, Vec2{0, static_cast<double>(height)},
        Vec2{static_cast<double>(width), static_cast<double>(height)}}) {
    const Vec2 d = fromIdealPixel(c);
    farthest = std::max(farthest, std::hypot(d.x, d.y));
  }
  // Walk the undistorted radius out until its image reaches that corner: the model must grow
  // all the way (a fold maps two radii to one pixel).
  const double step = farthest / 2000;
  for (double r = 0; r < 1e3 * farthest; r += step) {
    const double r2 = r * r;
    if (r * (1 + k1 * r2 + k2 * r2 * r2) >= farthest) return;
    if (!(1 + 3 * k1 * r2 + 5 * k2 * r2 * r2 > 1e-6))
      fail(
          "camera: the distortion (k1 {}, k2 {}) folds the image {:.0f} pixels from the principal "
          "point, inside the {} x {} "
          "image",
          k1, k2, focal * r * (1 + k1 * r2 + k2 * r2 * r2), width, height);
  }
}

Vec2 Homography::apply(Vec2 p) const {
  const Eigen::Vector3d q = H * Eigen::Vector3d(p.x, p.y, 1);
  return {q.x() / q.z(), q.y() / q.z()};
}

namespace {

// Translate to the centroid and scale to mean distance sqrt(2) (Hartley 1997).
Eigen::Matrix3d normaliser(const std::vector<Vec2>& pts) {
  Vec2 c{0, 0};
  for (Vec2 p : pts) c += p;
  c = c / static_cast<double>(pts.size());
  double mean = 0;
  for (Vec2 p : pts) mean += std::hypot(p.x - c.x, p.y - c.y);
  mean /= static_cast<double>(pts.size());
  if (!(mean > 0)) fail("homography: the points coincide");
  const double s = std::sqrt(2.0) / mean;
  Eigen::Matrix3d T;
  T << s, 0, -s * c.x, 0, s, -s * c.y, 0, 0, 1;
  return T;
}

}  // namespace

// Points that span a plane: four with no three nearly on a line (a triangle of them at least 1 %
// of the square of their spread), more with a spread in both directions of at least 1 % of the
// larger. Nearly collinear points still give a well-conditioned system once a lens's distortion
// is undone, and a map that squeezes the window onto a line.
namespace {

void checkSpread(const std::vector<Vec2>& points, const char* which) {
  Vec2 c{0, 0};
  for (Vec2 p : points) c = c + p;
  c = c * (1.0 / static_cast<double>(points.size()));
  double sxx = 0, syy = 0, sxy = 0;
  for (Vec2 p : points) {
    const Vec2 d = p - c;
    sxx += d.x * d.x;
    syy += d.y * d.y;
    sxy += d.x * d.y;
  }
  const double n = static_cast<double>(points.size()), tr = (sxx + syy) / n,
               det = (sxx * syy - sxy * sxy) / (n * n);
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double big = tr / 2 + disc, small = tr / 2 - disc;
  if (!(big > 0) || !(small > 1e-4 * big))
    fail("homography: the {} points are degenerate (collinear or repeated)", which);
  if (points.size() != 4) return;
  for (size_t i = 0; i < 4; ++i) {
    const Vec2 a = points[(i + 1) % 4], b = points[(i + 2) % 4], d = points[(i + 3) % 4];
    const double area = 0.5 * std::abs((b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x));
    if (!(area > 0.01 * tr))
      fail("homography: the {} points are degenerate (three of them on a line)", which);
  }
}

}  // namespace

Homography fitHomography(const std::vector<Vec2>& from, const std::vector<Vec2>& to,
                         const char* fromName, const char* toName) {
  if (from.size() != to.size())
    fail("homography: {} source and {} target points", from.size(), to.size());
  if (from.size() < 4) fail("homography: needs at least 4 point pairs, got {}", from.size());
  checkSpread(from, fromName);
  checkSpread(to, toName);
  const Eigen::Matrix3d Tf = normaliser(from), Tt = normaliser(to);
  const auto n = static_cast<Eigen::Index>(from.size());
  Eigen::MatrixXd A(2 * n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p =
        Tf * Eigen::Vector3d(from[static_cast<size_t>(i)].x, from[static_cast<size_t>(i)].y, 1);
    const Eigen::Vector3d q =
        Tt * Eigen::Vector3d(to[static_cast<size_t>(i)].x, to[static_cast<size_t>(i)].y, 1);
    const double x = p.x() / p.z(), y = p.y() / p.z(), u = q.x() / q.z(), v = q.y() / q.z();
    A.row(2 * i) << -x, -y, -1, 0, 0, 0, u * x, u * y, u;
    A.row(2 * i + 1) << 0, 0, 0, -x, -y, -1, v * x, v * y, v;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  // A unique solution needs rank 8: the second-smallest singular value clearly above zero.
  if (!(sv(7) > 1e-8 * sv(0)))
    fail("homography: the points are degenerate (collinear or repeated)");
  const Eigen::VectorXd h = svd.matrixV().col(8);
  Eigen::Matrix3d Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Eigen::Matrix3d H = Tt.inverse() * Hn * Tf;
  H /= H(2, 2) != 0 ? H(2, 2) : H.norm();
  // Degenerate configurations with exactly four points (three collinear) still give rank 8
  // but a singular map.
  if (!(std::abs(H.determinant()) > 1e-12 * std::pow(H.norm(), 3)))
    fail("homography: the points are degenerate (three of them on a line)");
  return {H};
}

bool sampleBilinear(const Image& img, Vec2 p, float* out) {
  const double x = p.x - 0.5, y = p.y - 0.5;
  if (!(x >= -0.5 && y >= -0.5 && x <= img.width() - 0.5 && y <= img.height() - 0.5)) return false;
  const int x0 = std::clamp(static_cast<int>(std::floor(x)), 0, img.width() - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(y)), 0, img.height() - 1);
  const int x1 = std::min(x0 + 1, img.width() - 1), y1 = std::min(y0 + 1, img.height() - 1);
  const double fx = std::clamp(x - x0, 0.0, 1.0), fy = std::clamp(y - y0, 0.0, 1.0);
  for (int c = 0; c < img.channels(); ++c) {
    const double top = (1 - fx) * img.at(x0, y0, c) + fx * img.at(x1, y0, c);
    const double bottom = (1 - fx) * img.at(x0, y1, c) + fx * img.at(x1, y1, c);
    out[c] = static_cast<float>((1 - fy) * top + fy * bottom);
  }
  return true;
}

// ---- Setup B's camera mapping ----------------------------------------------------------------

Vec2 ScreenMapping::toImage(Vec2 screen) const { return intrinsics.distort(normalised(screen)); }
Vec2 ScreenMapping::normalised(Vec2 screen) const {
  return intrinsics.fromIdealPixel(screenToIdeal.apply(screen));
}
Vec2 ScreenMapping::toScreen(Vec2 pixel) const {
  return screenToIdeal.inverse().apply(intrinsics.toIdealPixel(intrinsics.undistort(pixel)));
}

ScreenMapping fitScreenMapping(const Intrinsics& K, const std::vector<Vec2>& imagePoints,
                               const std::vector<Vec2>& screenPoints) {
  std::vector<Vec2> ideal;
  for (Vec2 p : imagePoints) ideal.push_back(K.toIdealPixel(K.undistort(p)));
  ScreenMapping m{K, fitHomography(screenPoints, ideal, "screen", "image"), 0};
  double sq = 0;
  for (size_t i = 0; i < imagePoints.size(); ++i) {
    const Vec2 d = m.toImage(screenPoints[i]) - imagePoints[i];
    sq += d.x * d.x + d.y * d.y;
  }
  m.rmsResidual = std::sqrt(sq / static_cast<double>(imagePoints.size()));
  return m;
}

}  // namespace luxfield
