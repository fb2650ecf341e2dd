// The reference path tracer: next-event estimation with multiple importance sampling (power
// heuristic) for every light that has a density (area, lightfield, luminaire); delta lights
// (point, spot, ies) by light sampling alone. Russian roulette after 3 bounces. Deterministic
// for a seed: pixel (x, y) of pass p draws from Rng(seed ^ hash(p), y * width + x), whatever
// the threads. Progressive in passes, with a progress bar.
#pragma once

#include <cstdint>

#include "luxfield/image/image.h"
#include "luxfield/render/scene.h"
#include "luxfield/util/rng.h"

namespace luxfield {

struct PathOptions {
  int spp = 64;
  int maxDepth = 32;
  uint64_t seed = 1;
  int passes = 0;  // 0: about 8 passes (progress granularity)
};

class PathTracer {
 public:
  PathTracer(const Scene& scene, int maxDepth);
  // Radiance arriving along -ray.d at ray.o.
  Color Li(Ray ray, Rng& rng) const;
  // Direct irradiance from the delta lights at p (normal n), with visibility: what Li cannot
  // see because no ray hits a point light (used by the irradiance probes of the tests).
  Color deltaIrradiance(Vec3 p, Vec3 n) const;
  const Scene& scene() const { return scene_; }

 private:
  const Scene& scene_;
  int maxDepth_;
};

struct PathRenderStats {
  int64_t nonFinite =
      0;  // camera samples whose radiance was NaN or infinite (dropped; a bug if not 0)
};

// Mean radiance per pixel (W / (m^2 sr)), RGB.
Image renderPath(const Scene& scene, const PathOptions& options, PathRenderStats* stats = nullptr);

inline double powerHeuristic(double a, double b) {
  const double a2 = a * a, b2 = b * b;
  return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

}  // namespace luxfield
