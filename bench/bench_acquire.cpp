// Simulated acquisition: the paper's projector geometry on a reduced view grid (5 x 5 views of
// the 41 x 41, 150 x 100 pixels each), at a fixed sample count, to give samples per second.
#include <benchmark/benchmark.h>

#include "luxfield/acquire/simulate.h"
#include "luxfield/util/progress.h"

namespace luxfield {

static void BM_SimulateProjector5x5Views(benchmark::State& state) {
  setQuiet(true);
  const auto lum = makeLuminaire("slide-projector");
  SimulationSpec spec;
  LightFieldGeometry& g = spec.geometry;
  g.Nu = g.Nv = 5;
  g.du = g.dv = 5.068e-3 / 4;
  g.W = 150;
  g.H = 100;
  g.ds = 27.15e-3 / 150;
  g.dt = 18.1e-3 / 100;
  g.sw = g.sh = 7;
  spec.accuracy = 1e-9;  // always the maximum below
  spec.maxSamplesPerPixel = static_cast<int>(state.range(0));
  SimulationReport report;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(*lum, spec, &report));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(g.viewCount() * g.pixelsPerView()) *
                          report.samplesPerPixel);
  state.counters["relative_error"] = report.relativeError;
}
BENCHMARK(BM_SimulateProjector5x5Views)->Arg(64)->Arg(256)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace luxfield
