#include "luxfield/luminaire/optics.h"
#include "luxfield/util/warp.h"

#include <cmath>

namespace luxfield {
namespace {
constexpr double kEps = 1e-9;
}

double ReflectorLamp::glassTransmittance(double cosAir) const {
  // Two interfaces, the same angle pair on both (parallel faces); no internal reflections.
  const double t = 1 - fresnelDielectric(cosAir, 1 / glassIndex);
  return t * t;
}

ReflectorLamp::HitInfo ReflectorLamp::nearest(Vec3 o, Vec3 d) const {
  HitInfo best;
  best.t = 1e30;
  auto consider = [&](double t, Hit type, Vec3 n, Color L, double refl) {
    if (t > kEps && t < best.t) best = {type, t, n, L, refl};
  };
  // Paraboloid cups, in each cup's frame (vertex at the origin, axis z): z = r^2 / (4 f).
  for (const Cup& c : cups) {
    const Frame fr = Frame::fromNormal(c.axis);
    const Vec3 ol = fr.toLocal(o - c.vertex), dl = fr.toLocal(d);
    const double f4 = 4 * c.focalLength;
    const double A = dl.x * dl.x + dl.y * dl.y, B = 2 * (ol.x * dl.x + ol.y * dl.y) - f4 * dl.z,
                 C = ol.x * ol.x + ol.y * ol.y - f4 * ol.z;
    double roots[2];
    int n = 0;
    if (std::abs(A) < 1e-14) {
      if (std::abs(B) > 1e-300) roots[n++] = -C / B;
    } else {
      const double disc = B * B - 4 * A * C;
      if (disc >= 0) {
        const double sq = std::sqrt(disc), q = -0.5 * (B + std::copysign(sq, B));
        roots[n++] = q / A;
        if (q != 0) roots[n++] = C / q;
      }
    }
    for (int i = 0; i < n; ++i) {
      const double t = roots[i];
      if (!(t > kEps) || t >= best.t) continue;
      const Vec3 pl = ol + dl * t;
      const double r2 = pl.x * pl.x + pl.y * pl.y;
      if (r2 > c.rimRadius * c.rimRadius) continue;
      if (r2 < c.holeRadius * c.holeRadius) {
        consider(t, Hit::Absorber, {}, {}, 0);
        continue;
      }
      consider(t, Hit::Mirror, normalize(fr.toWorld(Vec3(2 * pl.x, 2 * pl.y, -f4))), {},
               c.reflectance);
    }
  }
  for (const Sphere& s : spheres) {
    const Vec3 oc = o - s.centre;
    const double b = dot(oc, d), c = dot(oc, oc) - s.radius * s.radius, disc = b * b - c;
    if (disc < 0) continue;
    const double r = std::sqrt(disc);
    const double t = -b - r > kEps ? -b - r : -b + r;
    consider(t, Hit::Emitter, normalize(oc + d * t), s.radiance, 0);
  }
  for (const Square& q : squares) {
    const double dn = dot(d, q.axis);
    if (std::abs(dn) < 1e-15) continue;
    const double t = dot(q.centre - o, q.axis) / dn;
    const Frame fr = Frame::fromNormal(q.axis);
    const Vec3 pl = fr.toLocal(o + d * t - q.centre);
    if (std::abs(pl.x) > q.halfSize || std::abs(pl.y) > q.halfSize) continue;
    // Emits from its front face only; its back is black.
    if (dn < 0)
      consider(t, Hit::Emitter, q.axis, q.radiance, 0);
    else
      consider(t, Hit::Absorber, {}, {}, 0);
  }
  // Housing plane at rimZ: black except over the cups' openings.
  if (std::abs(d.z) > 1e-15) {
    const double t = (rimZ - o.z) / d.z;
    if (t > kEps && t < best.t) {
      const Vec3 p = o + d * t;
      bool open = false;
      for (const Cup& c : cups) {
        // Where the cup's axis crosses the housing plane.
        const Vec3 centre = c.vertex + c.axis * ((rimZ - c.vertex.z) / c.axis.z);
        open |= (p.x - centre.x) * (p.x - centre.x) + (p.y - centre.y) * (p.y - centre.y) <=
                c.rimRadius * c.rimRadius;
      }
      if (!open) consider(t, Hit::Absorber, {}, {}, 0);
    }
    // The glass's inner face.
    const double tg = (-glassThickness - o.z) / d.z;
    if (tg > kEps && tg < best.t) {
      const Vec3 p = o + d * tg;
      if (p.x * p.x + p.y * p.y <= glassRadius * glassRadius && d.z > 0)
        consider(tg, Hit::Exit, {}, {}, 0);
      else
        consider(tg, Hit::Absorber, {}, {}, 0);
    }
  }
  if (best.type == Hit::None) best.t = 0;
  return best;
}

ReflectorLamp::HitInfo ReflectorLamp::follow(Vec3& o, Vec3& d, double& throughput) const {
  for (int bounce = 0; bounce <= maxBounces; ++bounce) {
    const HitInfo h = nearest(o, d);
    if (h.type != Hit::Mirror) {
      o = o + d * h.t;
      return h;
    }
    o = o + d * h.t;
    d = normalize(reflect(d, h.normal));
    throughput *= h.reflectance;
  }
  return {};
}

Color ReflectorLamp::radiance(Vec3 origin, Vec3 w) const {
  if (!(w.z > 0)) return {0, 0, 0};
  const Vec3 q = origin - w * (origin.z / w.z);  // on z = 0
  if (q.x * q.x + q.y * q.y > glassRadius * glassRadius) return {0, 0, 0};
  // Back through the slab: the ray is displaced, its direction in air unchanged.
  const Vec3 back = -w;
  const auto inGlass = refract(back, {0, 0, 1}, 1 / glassIndex);
  Vec3 o = q + *inGlass * (glassThickness / -inGlass->z);
  if (o.x * o.x + o.y * o.y > glassRadius * glassRadius) return {0, 0, 0};
  Vec3 d = back;
  double throughput = glassTransmittance(w.z);
  const HitInfo h = follow(o, d, throughput);
  if (h.type != Hit::Emitter) return {0, 0, 0};
  return {h.radiance[0] * throughput, h.radiance[1] * throughput, h.radiance[2] * throughput};
}

std::optional<EmittedRay> ReflectorLamp::sample(Rng& rng) const {
  // 1. An emitter in proportion to its power (pi L A, mean over channels), a point on it
  //    uniformly, a cosine-weighted direction about its normal.
  std::vector<double> weights;
  double total = 0;
  for (const Sphere& s : spheres)
    total += (s.radiance[0] + s.radiance[1] + s.radiance[2]) / 3 * 4 * kPi * s.radius * s.radius;
  for (const Square& q : squares)
    total += (q.radiance[0] + q.radiance[1] + q.radiance[2]) / 3 * 4 * q.halfSize * q.halfSize;
  double pick = rng.uniform() * total, prob = 0, area = 0;
  Vec3 p, n;
  Color L{};
  bool chosen = false;
  for (const Sphere& s : spheres) {
    const double w =
        (s.radiance[0] + s.radiance[1] + s.radiance[2]) / 3 * 4 * kPi * s.radius * s.radius;
    if (!chosen && pick < w) {
      n = sampleUniformSphere({rng.uniform(), rng.uniform()});
      p = s.centre + n * s.radius;
      L = s.radiance;
      prob = w / total;
      area = 4 * kPi * s.radius * s.radius;
      chosen = true;
    }
    pick -= w;
  }
  for (const Square& q : squares) {
    const double w =
        (q.radiance[0] + q.radiance[1] + q.radiance[2]) / 3 * 4 * q.halfSize * q.halfSize;
    if (!chosen && pick < w) {
      const Frame fr = Frame::fromNormal(q.axis);
      p = q.centre + fr.toWorld(Vec3((2 * rng.uniform() - 1) * q.halfSize,
                                     (2 * rng.uniform() - 1) * q.halfSize, 0));
      n = q.axis;
      L = q.radiance;
      prob = w / total;
      area = 4 * q.halfSize * q.halfSize;
      chosen = true;
    }
    pick -= w;
  }
  if (!chosen) return std::nullopt;
  const Frame frame = Frame::fromNormal(n);
  Vec3 d = frame.toWorld(sampleCosineHemisphere({rng.uniform(), rng.uniform()}));
  // pdf (area x projected solid angle) = prob / area / pi; power = L / pdf.
  const double pdf = prob / (area * kPi);
  double throughput = 1;
  Vec3 o = p + d * 1e-9;
  // 2. Through the reflectors to the glass, or absorbed.
  const HitInfo h = follow(o, d, throughput);
  if (h.type != Hit::Exit) return std::nullopt;
  const auto inGlass = refract(d, {0, 0, 1}, 1 / glassIndex);
  const Vec3 top = o + *inGlass * (glassThickness / inGlass->z);
  if (top.x * top.x + top.y * top.y > glassRadius * glassRadius) return std::nullopt;
  throughput *= glassTransmittance(d.z);
  return EmittedRay{{top.x, top.y, 0},
                    d,
                    {L[0] * throughput / pdf, L[1] * throughput / pdf, L[2] * throughput / pdf},
                    pdf};
}

Color ReflectorLamp::estimateFlux(int64_t samples, uint64_t seed) const {
  return meanSampledPower([this](Rng& rng) { return sample(rng); }, samples, seed);
}

double ReflectorLamp::maxExitAngle() const {
  // Bounded by the steepest straight line from any emitter through the glass's rim.
  double best = 0;
  for (const Sphere& s : spheres)
    best = std::max(best, std::atan2(glassRadius + std::hypot(s.centre.x, s.centre.y) + s.radius,
                                     -s.centre.z - glassThickness - s.radius));
  for (const Square& q : squares)
    best = std::max(best,
                    std::atan2(glassRadius + std::hypot(q.centre.x, q.centre.y) + 1.5 * q.halfSize,
                               -q.centre.z - glassThickness));
  return std::min(best, kPi / 2 * 0.999);
}

}  // namespace luxfield
