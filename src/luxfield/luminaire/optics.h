// Geometric optics for the physical luminaire models: reflection, refraction, Fresnel, and a
// reflector lamp built from paraboloid cups, emitters, a black housing and a flat front glass.
// One nearest-hit routine serves both directions, so the backward radiance and the forward
// sampler describe the same light by construction.
#pragma once

#include <optional>
#include <vector>

#include "luxfield/luminaire/luminaire.h"
#include "luxfield/util/optics.h"

namespace luxfield {

// A lamp: emitters (spheres and squares, Lambertian; a square emits from its front face along
// `axis`), paraboloid reflector cups (vertex, axis, focal length; r < holeRadius is the black
// socket; r <= rimRadius), a black housing plane at rimZ with a hole where each cup's axis
// crosses it, and a flat front glass slab from z = -glassThickness to z = 0 of radius
// glassRadius. Everything else inside is black.
struct ReflectorLamp {
  struct Cup {
    Vec3 vertex;
    Vec3 axis;  // unit, roughly +z
    double focalLength, holeRadius, rimRadius, reflectance;
    Vec3 focus() const { return vertex + axis * focalLength; }
  };
  struct Sphere {
    Vec3 centre;
    double radius;
    Color radiance;
  };
  struct Square {
    Vec3 centre;
    Vec3 axis;  // unit normal of the emitting face
    double halfSize;
    Color radiance;
  };
  std::vector<Cup> cups;
  std::vector<Sphere> spheres;
  std::vector<Square> squares;
  double rimZ = -0.005;
  double glassThickness = 0.0015, glassRadius = 0.011, glassIndex = 1.5;
  int maxBounces = 6;

  // Backward: radiance leaving along the line (origin, w).
  Color radiance(Vec3 origin, Vec3 w) const;
  // Forward: one emitted ray, or nothing when the light is absorbed.
  std::optional<EmittedRay> sample(Rng& rng) const;
  // Flux by forward sampling (deterministic for the seed).
  Color estimateFlux(int64_t samples, uint64_t seed) const;
  double maxExitAngle() const;

 private:
  enum class Hit { None, Emitter, Mirror, Absorber, Exit };
  struct HitInfo {
    Hit type = Hit::None;
    double t = 0;
    Vec3 normal;
    Color radiance{0, 0, 0};
    double reflectance = 0;
  };
  HitInfo nearest(Vec3 o, Vec3 d) const;
  // Follows a ray inside the lamp until it meets an emitter, is absorbed or reaches the glass.
  // Returns the final hit; throughput multiplies by the mirror reflectances met.
  HitInfo follow(Vec3& o, Vec3& d, double& throughput) const;
  double glassTransmittance(double cosAir) const;
};

}  // namespace luxfield
