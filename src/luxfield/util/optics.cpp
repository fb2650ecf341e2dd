#include "luxfield/util/optics.h"

#include <cmath>

namespace luxfield {

Vec3 reflect(Vec3 d, Vec3 n) { return d - n * (2 * dot(d, n)); }

std::optional<Vec3> refract(Vec3 d, Vec3 n, double eta) {
  if (dot(d, n) > 0) n = -n;  // n faces the incident side
  const double cosI = -dot(d, n);
  const double sin2T = eta * eta * (1 - cosI * cosI);
  if (sin2T > 1) return std::nullopt;
  const double cosT = std::sqrt(1 - sin2T);
  return normalize(d * eta + n * (eta * cosI - cosT));
}

double fresnelDielectric(double cosI, double eta) {
  const double sin2T = eta * eta * (1 - cosI * cosI);
  if (sin2T >= 1) return 1;
  const double cosT = std::sqrt(1 - sin2T);
  const double rs = (eta * cosI - cosT) / (eta * cosI + cosT);
  const double rp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return 0.5 * (rs * rs + rp * rp);
}

}  // namespace luxfield
