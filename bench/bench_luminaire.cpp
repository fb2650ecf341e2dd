// Luminaire models: backward radiance queries and forward samples per second.
#include <benchmark/benchmark.h>

#include <map>

#include "luxfield/luminaire/luminaire.h"

namespace luxfield {
namespace {

const Luminaire& model(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Luminaire>> cache;
  auto& p = cache[name];
  if (!p) p = makeLuminaire(name);
  return *p;
}

void backward(benchmark::State& state, const char* name) {
  const Luminaire& lum = model(name);
  const ExitRegion ex = lum.exitRegion();
  Rng rng(1);
  std::vector<std::pair<Vec3, Vec3>> rays(4096);
  for (auto& [o, w] : rays) {
    o = Vec3(ex.xMin + (ex.xMax - ex.xMin) * rng.uniform(),
             ex.yMin + (ex.yMax - ex.yMin) * rng.uniform(), 0);
    w = normalize(Vec3(0.6 * (rng.uniform() - 0.5), 0.6 * (rng.uniform() - 0.5), 1));
  }
  for (auto _ : state)
    for (const auto& [o, w] : rays) benchmark::DoNotOptimize(lum.radiance(o, w));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rays.size()));
}

void forward(benchmark::State& state, const char* name) {
  const Luminaire& lum = model(name);
  Rng rng(2);
  for (auto _ : state)
    for (int i = 0; i < 4096; ++i) benchmark::DoNotOptimize(lum.sample(rng));
  state.SetItemsProcessed(state.iterations() * 4096);
}

}  // namespace

BENCHMARK_CAPTURE(backward, SlideProjector, "slide-projector");
BENCHMARK_CAPTURE(backward, Maglite, "maglite");
BENCHMARK_CAPTURE(backward, LedFlashlight, "led-flashlight");
BENCHMARK_CAPTURE(backward, BikeLight, "bike-light");
BENCHMARK_CAPTURE(forward, SlideProjector, "slide-projector");
BENCHMARK_CAPTURE(forward, Maglite, "maglite");
BENCHMARK_CAPTURE(forward, LedFlashlight, "led-flashlight");
BENCHMARK_CAPTURE(forward, BikeLight, "bike-light");

}  // namespace luxfield
