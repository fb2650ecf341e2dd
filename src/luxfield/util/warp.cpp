#include "luxfield/util/warp.h"

#include <algorithm>
#include <cmath>

namespace luxfield {

namespace {

// phi in [0, 2 pi) of (x, y) as the unit interval's coordinate, below 1.
double phiCoordinate(double x, double y) {
  double phi = std::atan2(y, x);
  if (phi < 0) phi += 2 * kPi;
  return std::min(phi / (2 * kPi), std::nextafter(1.0, 0.0));
}

// A unit direction of cosine z at azimuth 2 pi v.
Vec3 direction(double z, double v) {
  const double r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * v;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

Vec2 sampleUniformDisk(Vec2 u) {
  const double r = std::sqrt(u.x), phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi)};
}

Vec2 invertUniformDisk(Vec2 p) {
  return {std::clamp(p.x * p.x + p.y * p.y, 0.0, 1.0), phiCoordinate(p.x, p.y)};
}

Vec3 sampleUniformSphere(Vec2 u) { return direction(1 - 2 * u.x, u.y); }

Vec2 invertUniformSphere(Vec3 w) {
  return {std::clamp((1 - w.z) / 2, 0.0, 1.0), phiCoordinate(w.x, w.y)};
}

Vec3 sampleUniformCone(Vec2 u, double cosThetaMax) {
  return direction(1 - u.x * (1 - cosThetaMax), u.y);
}

double uniformConePdf(Vec3 w, double cosThetaMax) {
  return w.z >= cosThetaMax && cosThetaMax < 1 ? 1 / (2 * kPi * (1 - cosThetaMax)) : 0;
}

Vec2 invertUniformCone(Vec3 w, double cosThetaMax) {
  return {std::clamp((1 - w.z) / (1 - cosThetaMax), 0.0, 1.0), phiCoordinate(w.x, w.y)};
}

Vec3 sampleCosineHemisphere(Vec2 u) {
  const Vec2 d = sampleUniformDisk(u);
  return {d.x, d.y, std::sqrt(std::max(0.0, 1 - u.x))};
}

double cosineHemispherePdf(Vec3 w) { return w.z > 0 ? w.z / kPi : 0; }

Vec2 invertCosineHemisphere(Vec3 w) { return invertUniformDisk({w.x, w.y}); }

Vec3 sampleCosineCone(Vec2 u, double sinThetaMax2) {
  return direction(std::sqrt(1 - u.x * sinThetaMax2), u.y);
}

double cosineConePdf(Vec3 w, double sinThetaMax2) {
  return w.z > 0 && 1 - w.z * w.z <= sinThetaMax2 * (1 + 1e-12) && sinThetaMax2 > 0
             ? w.z / (kPi * sinThetaMax2)
             : 0;
}

Vec2 invertCosineCone(Vec3 w, double sinThetaMax2) {
  return {std::clamp((1 - w.z * w.z) / sinThetaMax2, 0.0, 1.0), phiCoordinate(w.x, w.y)};
}

}  // namespace luxfield
