// One render as a user asks for it (the CLI's render, Python's render, the demo): the integrator
// with its options, repeated with several seeds, and what it cost. The image is the renders'
// mean; with two seeds or more, its noise is measured (render/seeds.h).
#pragma once

#include <cstdint>

#include "luxfield/image/image.h"
#include "luxfield/image/metrics.h"
#include "luxfield/render/pathtracer.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/render/scene.h"

namespace luxfield {

enum class RenderIntegrator { Path, PhotonMap };
RenderIntegrator parseRenderIntegrator(const std::string& s);  // "path", "photonmap"

struct RenderJob {
  RenderIntegrator integrator = RenderIntegrator::Path;
  PathOptions path;               // the path tracer's (its seed is each render's)
  PhotonRenderOptions photonMap;  // the photon mapper's (its seed is each render's)
  int seeds = 1;                  // renders, with seeds seed, seed + 1, ...
  uint64_t seed = 1;
};

struct RenderJobReport {
  PhotonRenderStats photons;  // summed over the renders (photon mapping)
  int64_t nonFinite = 0;      // camera samples dropped as NaN or infinite (a bug if not 0)
  RegionNoise noise;          // seeds >= 2
  double seconds = 0;
};

// The photon maps' memory, estimated before any photon is traced: 48 bytes a stored photon (its
// node and record), one stored direct or caustic photon per emitted one at most, about four
// global ones (the bounces of a bright room). A request beyond 80 % of this machine's memory is
// refused (parameter "photons"), instead of tracing for hours and then failing.
void checkPhotonMemory(const PhotonCounts& counts);

// Checks the options (photons at least 1, their memory) and renders.
Image render(const Scene& scene, const RenderJob& job, RenderJobReport* report = nullptr);

}  // namespace luxfield
