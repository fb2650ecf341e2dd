// Photon tracing (docs/PHOTONS.md): photons emitted from every light, bounced through the scene
// and stored in the direct, global and caustic maps.
#include "luxfield/render/photonmap.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <mutex>
#include <queue>

#include "luxfield/render/pathtracer.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"

namespace luxfield {

namespace {

enum class MapKind { Direct, Global, Caustic };

// The stored photons, in blocks of emitted photons (the map is built from them in turn).
namespace {

// One photon from its emission through the scene: stored where its map keeps it (direct: the
// first diffuse hit; caustic: the first diffuse hit after specular bounces only; global: every
// diffuse hit after the first diffuse bounce), Russian roulette on the change of power.
void tracePhoton(const Scene& scene, MapKind kind, const LightEmission& emission, Color power,
                 int light, int maxDepth, Rng& rng, std::vector<Photon>& stored) {
  Ray ray{spawnPoint(emission.origin, emission.direction, emission.direction), emission.direction,
          0, 1e30};
  bool specularOnly = true;
  for (int depth = 0; depth < maxDepth; ++depth) {
    SurfaceHit h;
    double t = 0;
    if (!scene.intersect(ray, h, t)) break;
    if (h.light >= 0 || !h.material) break;  // absorbed by an emitter
    const Material* m = h.material;
    const Vec3 nrm = shadingNormal(h, ray.d);
    if (!m->delta()) {
      const Photon ph{h.p, ray.d, dot(h.ng, ray.d) < 0 ? h.ng : -h.ng, power, light};
      if (kind == MapKind::Direct) {
        if (depth == 0) stored.push_back(ph);
        break;
      }
      if (kind == MapKind::Caustic) {
        if (depth > 0 && specularOnly) stored.push_back(ph);
        break;
      }
      if (!specularOnly) stored.push_back(ph);  // global: after at least one diffuse bounce
      specularOnly = false;
    } else if (kind == MapKind::Direct) {
      break;
    }
    const Frame frame = Frame::fromNormal(nrm);
    const Vec3 wo = frame.toLocal(-ray.d);
    const std::optional<BsdfSample> bs =
        m->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
    if (!bs || !(bs->pdf > 0)) break;
    const Color next = power * bs->f * (std::abs(bs->wi.z) / bs->pdf * m->photonScale(wo, bs->wi));
    // Russian roulette on the change of power.
    const double q = std::min(1.0, next.max() / std::max(1e-300, power.max()));
    if (rng.uniform() >= q) break;
    power = next / q;
    const Vec3 dir = frame.toWorld(bs->wi);
    ray = spawnRay(h.p, h.ng, dir);
  }
}

// The photons [first, last) of a map emitted, light by light in batches (a measured light field's
// batched emission): each one's light and emission.
struct EmittedBlock {
  std::vector<uint32_t> lightOf;
  std::vector<std::optional<LightEmission>> emitted;
};

EmittedBlock emitBlock(const Scene& scene, const Distribution1D& lights,
                       const SobolSequence& sequence, PhotonNumbers numbers, uint64_t kindSeed,
                       int64_t b, int64_t first, int64_t last) {
  const size_t count = static_cast<size_t>(last - first);
  EmittedBlock out;
  std::vector<uint32_t>& lightOf = out.lightOf;
  std::vector<std::optional<LightEmission>>& emitted = out.emitted;
  lightOf.resize(count);
  emitted.resize(count);
  std::vector<size_t> perLight(lights.size() + 1, 0);
  // Picks and the lights' numbers: from the sequence, by the photon's index among all the map's
  // photons, or from a stream of their own; the bounces from rng.
  Rng emission(kindSeed ^ 0x656d6974u, static_cast<uint64_t>(b));
  // Dimensions 0-3 for the light's numbers (2 and 3 a light field's direction), 4 for the pick;
  // photon i takes the sequence's point i ^ (i >> 1) (Gray-code order: one direction number a
  // coordinate, SobolSequence::grayCodeRun).
  thread_local std::vector<double> quasi;
  if (numbers == PhotonNumbers::QuasiRandom) {
    quasi.resize(5 * count);
    for (int dim = 0; dim < 5; ++dim)
      sequence.grayCodeRun(static_cast<uint32_t>(first), dim,
                           std::span(quasi).subspan(static_cast<size_t>(dim) * count, count));
  }
  const auto number = [&](size_t i, int dim) {
    return numbers == PhotonNumbers::QuasiRandom ? quasi[static_cast<size_t>(dim) * count + i]
                                                 : emission.uniform();
  };
  for (size_t i = 0; i < count; ++i) {
    lightOf[i] = static_cast<uint32_t>(lights.sample(number(i, 4)).index);
    ++perLight[lightOf[i] + 1];
  }
  for (size_t l = 0; l < lights.size(); ++l) perLight[l + 1] += perLight[l];
  {
    std::vector<size_t> slot(count), next(perLight.begin(), perLight.end() - 1);
    std::vector<Uniform4> u(count);
    for (size_t i = 0; i < count; ++i) {
      slot[i] = next[lightOf[i]]++;
      u[slot[i]] = {number(i, 0), number(i, 1), number(i, 2), number(i, 3)};
    }
    std::vector<std::optional<LightEmission>> grouped(count);
    for (size_t l = 0; l < lights.size(); ++l) {
      const size_t at = perLight[l], size = perLight[l + 1] - perLight[l];
      if (size > 0)
        scene.lights[l]->sampleEmissions(std::span<const Uniform4>(u).subspan(at, size), emission,
                                         std::span(grouped).subspan(at, size));
    }
    for (size_t i = 0; i < count; ++i) emitted[i] = std::move(grouped[slot[i]]);
  }
  return out;
}

}  // namespace

std::vector<std::vector<Photon>> traceMap(const Scene& scene, const Distribution1D& lights,
                                          MapKind kind, int64_t n, uint64_t seed, int maxDepth,
                                          PhotonNumbers numbers, Progress& progress) {
  if (n <= 0 || lights.size() == 0 || !(lights.total() > 0)) return {};
  if (numbers == PhotonNumbers::QuasiRandom && n > (int64_t{1} << 32))
    failParameter("photon numbers",
                  "quasi-random photons are indexed in 32 bits: at most 2^32 a map, not {}", n);
  constexpr int64_t kBlock = 4096;
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<Photon>> parts(static_cast<size_t>(blocks));
  const uint64_t kindSeed = seed ^ mixBits(static_cast<uint64_t>(kind) + 0x70686f74);
  const SobolSequence sequence(mixBits(kindSeed ^ 0x7175617369ULL));
  parallelFor(0, blocks, [&](int64_t b) {
    Rng rng(kindSeed, static_cast<uint64_t>(b));
    std::vector<Photon>& stored = parts[static_cast<size_t>(b)];
    // The block's photons are emitted first, light by light in batches (a measured light field's
    // batched emission), then traced in turn.
    const int64_t first = b * kBlock, last = std::min(n, (b + 1) * kBlock);
    const size_t count = static_cast<size_t>(last - first);
    stored.reserve(
        count);  // a direct or caustic photon is stored at most once, a global one about as often
    EmittedBlock block = emitBlock(scene, lights, sequence, numbers, kindSeed, b, first, last);
    for (int64_t i = first; i < last; ++i) {
      const uint32_t light = block.lightOf[static_cast<size_t>(i - first)];
      const std::optional<LightEmission>& e = block.emitted[static_cast<size_t>(i - first)];
      if (!e || e->power.isBlack()) continue;
      const Color power = e->power / (static_cast<double>(n) * lights.pmf(light));
      tracePhoton(scene, kind, *e, power, static_cast<int>(light), maxDepth, rng, stored);
    }
    progress.advance();
  });
  return parts;
}

}  // namespace

PhotonMaps tracePhotons(const Scene& scene, const PhotonCounts& counts, uint64_t seed, int maxDepth,
                        PhotonNumbers numbers) {
  if (counts.direct < 0 || counts.global < 0 || counts.caustic < 0)
    fail("photons: counts must not be negative");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> w;
  for (const auto& l : scene.lights) w.push_back(std::max(0.0, l->power().luminance()));
  PhotonMaps maps;
  if (w.empty()) return maps;
  const Distribution1D lights(w, Lookup::Alias);
  const int64_t blocks = (counts.direct + 4095) / 4096 + (counts.global + 4095) / 4096 +
                         (counts.caustic + 4095) / 4096;
  Progress progress("photons", blocks);
  maps.direct = PhotonMap(
      traceMap(scene, lights, MapKind::Direct, counts.direct, seed, maxDepth, numbers, progress));
  maps.global = PhotonMap(
      traceMap(scene, lights, MapKind::Global, counts.global, seed, maxDepth, numbers, progress));
  maps.caustic = PhotonMap(
      traceMap(scene, lights, MapKind::Caustic, counts.caustic, seed, maxDepth, numbers, progress));
  progress.done();
  maps.emitted = counts.direct + counts.global + counts.caustic;
  maps.emitSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return maps;
}

}  // namespace luxfield
