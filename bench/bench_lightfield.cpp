// Radiance queries and projections on a paper-sized light field: 41 x 41 views of 150 x 100
// pixels (Setup A: grid step 1.267 mm = 7 pixels of 0.181 mm, zS 20 mm, d 35 mm).
#include <benchmark/benchmark.h>

#include "luxfield/lightfield/nonnegative.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/rng.h"
#include "paper_geometry.h"

namespace luxfield {
namespace {

const LightField& paperLightField(StorageKind storage) {
  static auto make = [](StorageKind s) {
    const LightFieldGeometry g = paperGeometry(41);
    return makeSpanLightField(g, {}, beamCoefficients(20e-3, 0.15, g.d), s);
  };
  static const LightField f = make(StorageKind::Float32);
  static const LightField r = make(StorageKind::SignedRgbe);
  return storage == StorageKind::Float32 ? f : r;
}

void radianceQueries(benchmark::State& state, Reconstruction method, StorageKind storage) {
  const LightField& lf = paperLightField(storage);
  Rng rng(1);
  std::vector<TwoPlaneRay> rays(4096);
  for (auto& r : rays) {
    r.u = 0.04 * (rng.uniform() - 0.5);
    r.v = 0.04 * (rng.uniform() - 0.5);
    r.s = r.u + 0.01 * (rng.uniform() - 0.5);
    r.t = r.v + 0.01 * (rng.uniform() - 0.5);
  }
  for (auto _ : state)
    for (const auto& r : rays) benchmark::DoNotOptimize(lf.radiance(r, method));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rays.size()));
}

}  // namespace

static void BM_RadianceExactFloat32(benchmark::State& s) {
  radianceQueries(s, Reconstruction::Exact, StorageKind::Float32);
}
static void BM_RadianceApproxFloat32(benchmark::State& s) {
  radianceQueries(s, Reconstruction::Approximate, StorageKind::Float32);
}
static void BM_RadianceExactRgbe(benchmark::State& s) {
  radianceQueries(s, Reconstruction::Exact, StorageKind::SignedRgbe);
}
BENCHMARK(BM_RadianceExactFloat32);
BENCHMARK(BM_RadianceApproxFloat32);
BENCHMARK(BM_RadianceExactRgbe);

// A 256 x 256 projection at 750 mm (1.2 m x 1.2 m), exact closed-form integration.
static void BM_Project256PaperSized(benchmark::State& state) {
  const LightField& lf = paperLightField(StorageKind::Float32);
  ProjectionSpec p;
  p.distance = 0.75;
  p.width = p.height = 1.2;
  p.resX = p.resY = 256;
  for (auto _ : state) benchmark::DoNotOptimize(project(lf, p));
}
BENCHMARK(BM_Project256PaperSized)->Unit(benchmark::kSecond)->Iterations(1);

// The non-negative field (lightfield/nonnegative.h) of a paper-sized measurement with negative
// coefficients: the beam with a fifth of its coefficients (one in five, at random) turned into
// undershoots of -0.3 times their value minus 1 % of the peak (ringing and noise).
static void BM_NonNegativePaperSized(benchmark::State& state) {
  static const LightField measured = [] {
    const LightField& beam = paperLightField(StorageKind::Float32);
    std::vector<float> v = beam.viewData();
    float peak = 0;
    for (float x : v) peak = std::max(peak, x);
    Rng rng(5);
    for (size_t i = 0; i < v.size(); i += 3)
      if (rng.uniform() < 0.2)
        for (size_t c = 0; c < 3; ++c) v[i + c] = -0.3f * v[i + c] - 0.01f * peak;
    return LightField(beam.geometry(), beam.info(), v, StorageKind::Half);
  }();
  NonNegativeStats stats;
  for (auto _ : state) benchmark::DoNotOptimize(makeNonNegative(measured, &stats));
  state.counters["negative share"] =
      static_cast<double>(stats.negativeCoefficients) / static_cast<double>(stats.coefficients);
  state.counters["moved flux"] = stats.movedFlux;
  state.counters["transport s"] = stats.seconds;
}
BENCHMARK(BM_NonNegativePaperSized)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace luxfield
