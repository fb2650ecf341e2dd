// Simulated acquisition: the paper's projector geometry on a reduced view grid (5 x 5 views of
// the 41 x 41, 150 x 100 pixels each), at a fixed sample count, to give samples per second.
#include <benchmark/benchmark.h>

#include "luxfield/acquire/simulate.h"
#include "luxfield/util/progress.h"
#include "paper_geometry.h"

namespace luxfield {

static void BM_SimulateProjector5x5Views(benchmark::State& state) {
  setQuiet(true);
  const auto lum = makeLuminaire("slide-projector");
  SimulationSpec spec;
  spec.geometry = paperGeometry(5);
  const LightFieldGeometry& g = spec.geometry;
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
