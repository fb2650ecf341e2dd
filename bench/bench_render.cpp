// Rays per second through Embree on the cloister (about 14,000 triangles), and path
// tracer samples per second, on this machine.
#include <benchmark/benchmark.h>

#include "luxfield/render/pathtracer.h"
#include "luxfield/render/scene.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

std::unique_ptr<Scene> cloister(const nlohmann::json& lights) {
  const nlohmann::json j = {
      {"camera",
       {{"eye", {2.0, 1.7, 2.0}},
        {"target", {17, 2.2, 3.4}},
        {"fov", 65},
        {"resolution", {160, 120}}}},
      {"materials", {{"stone", {{"type", "diffuse"}, {"albedo", {0.7, 0.66, 0.6}}}}}},
      {"shapes", {{{"type", "cloister"}, {"material", "stone"}}}},
      {"lights", lights}};
  return parseScene(j, ".", "bench");
}

const nlohmann::json kSky = {{{"type", "area"},
                              {"corner", {3.4, 14, 3.4}},
                              {"edge1", {13.2, 0, 0}},
                              {"edge2", {0, 0, 13.2}},
                              {"radiance", 1}}};

void rays(benchmark::State& state, bool shadow) {
  auto scene = cloister(kSky);
  Rng rng(1);
  std::vector<Ray> rs(1 << 14);
  for (Ray& r : rs) {
    r.o = Vec3(1 + 18 * rng.uniform(), 0.2 + 3 * rng.uniform(), 1 + 18 * rng.uniform());
    const double z = 2 * rng.uniform() - 1, phi = 2 * kPi * rng.uniform(), s = std::sqrt(1 - z * z);
    r.d = Vec3(s * std::cos(phi), z, s * std::sin(phi));
    r.tmax = shadow ? 5.0 : 1e30;
  }
  AccelHit h;
  for (auto _ : state)
    for (const Ray& r : rs) {
      if (shadow)
        benchmark::DoNotOptimize(scene->accel().occluded(r));
      else
        benchmark::DoNotOptimize(scene->accel().intersect(r, h));
    }
  state.counters["triangles"] = static_cast<double>(scene->primitiveCount());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rs.size()));
}

}  // namespace

static void BM_EmbreeClosestHitCloister(benchmark::State& s) { rays(s, false); }
static void BM_EmbreeOcclusionCloister(benchmark::State& s) { rays(s, true); }
BENCHMARK(BM_EmbreeClosestHitCloister);
BENCHMARK(BM_EmbreeOcclusionCloister);

// Full path-traced samples (camera ray, all bounces, NEE) per second, 160 x 120 x 4 spp on both
// cores.
static void BM_PathSamplesCloisterSky(benchmark::State& state) {
  setQuiet(true);
  auto scene = cloister(kSky);
  for (auto _ : state) benchmark::DoNotOptimize(renderPath(*scene, {.spp = 4, .seed = 1}));
  state.SetItemsProcessed(state.iterations() * 160 * 120 * 4);
}
BENCHMARK(BM_PathSamplesCloisterSky)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace luxfield
