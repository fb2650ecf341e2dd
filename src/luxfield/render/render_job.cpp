#include "luxfield/render/render_job.h"

#include <chrono>

#include "luxfield/render/seeds.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"

namespace luxfield {

RenderIntegrator parseRenderIntegrator(const std::string& s) {
  if (s == "path") return RenderIntegrator::Path;
  if (s == "photonmap") return RenderIntegrator::PhotonMap;
  failParameter("integrator", "'{}' is unknown (path or photonmap)", s);
}

void checkPhotonMemory(const PhotonCounts& c) {
  const double stored = static_cast<double>(c.direct) + static_cast<double>(c.caustic) +
                        4.0 * static_cast<double>(c.global);
  const double bytes = 48 * stored, memory = physicalMemoryBytes();
  if (memory > 0 && bytes > 0.8 * memory)
    failParameter("photons",
                  "{} direct, {} global and {} caustic photons need about {:.0f} GB for their "
                  "maps, more than this "
                  "machine's {:.0f} GB allow (give fewer photons or global photons)",
                  c.direct, c.global, c.caustic, bytes / 1e9, memory / 1e9);
}

Image render(const Scene& scene, const RenderJob& job, RenderJobReport* report) {
  if (job.integrator == RenderIntegrator::PhotonMap) {
    if (job.photonMap.photons.direct < 1) failParameter("photons", "at least 1");
    checkPhotonMemory(job.photonMap.photons);
  }
  if (job.seeds < 1) failParameter("seeds", "at least 1, got {}", job.seeds);
  const auto t0 = std::chrono::steady_clock::now();
  RenderJobReport r;
  auto renderOnce = [&](uint64_t seed) -> Image {
    if (job.integrator == RenderIntegrator::Path) {
      PathOptions o = job.path;
      o.seed = seed;
      PathRenderStats ps;
      Image img = renderPath(scene, o, &ps);
      r.nonFinite += ps.nonFinite;
      return img;
    }
    PhotonRenderOptions o = job.photonMap;
    o.seed = seed;
    PhotonRenderStats one;
    Image img = renderPhotonMap(scene, o, &one);
    if (r.photons.emitted == 0) {
      r.photons = one;
    } else {
      r.photons.tableSeconds += one.tableSeconds;
      r.photons.emitSeconds += one.emitSeconds;
      r.photons.emitted += one.emitted;
      r.photons.precomputeSeconds += one.precomputeSeconds;
      r.photons.renderSeconds += one.renderSeconds;
    }
    r.nonFinite += one.nonFinite;
    return img;
  };
  SeededRender seeded = renderWithSeeds(renderOnce, job.seeds, job.seed);
  r.noise = seeded.noise;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report) *report = r;
  return std::move(seeded.image);
}

}  // namespace luxfield
