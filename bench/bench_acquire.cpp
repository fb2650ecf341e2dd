// Simulated acquisition, the paper's projector configuration (Section 6.1: setup A, 41 x 41
// views, 150 x 100 pixels, dual filter 5.068 mm printed at 1016 dpi, projector 20 mm in front of
// S, sensor 35 mm behind it): the whole measurement with the exact integral at the default
// accuracy (the target: at most 2 minutes here), and Monte Carlo on 5 x 5 of the views at
// fixed sample counts for its samples per second and the error it reaches.
#include <benchmark/benchmark.h>

#include "luxfield/acquire/simulate.h"
#include "luxfield/util/progress.h"
#include "paper_geometry.h"

namespace luxfield {

static void BM_SimulateProjectorPaper41x41Exact(benchmark::State& state) {
  setQuiet(true);
  const auto lum = makeLuminaire("slide-projector");
  SimulationSpec spec;
  spec.geometry = paperGeometry(41);
  SimulationReport report;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(*lum, spec, &report));
  state.counters["relative_error"] = report.relativeError;
  state.counters["pixel_split"] = report.pixelSplit;
  state.counters["mc_check_diff"] = report.checkDifference;
  state.counters["mc_check_noise"] = report.checkNoise;
}
BENCHMARK(BM_SimulateProjectorPaper41x41Exact)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

static void BM_SimulateProjector5x5ViewsMonteCarlo(benchmark::State& state) {
  setQuiet(true);
  const auto lum = makeLuminaire("slide-projector");
  SimulationSpec spec;
  spec.geometry = paperGeometry(5);
  spec.integrator = Integrator::MonteCarlo;
  const LightFieldGeometry& g = spec.geometry;
  spec.accuracy = 1e-9;  // always the maximum below
  spec.maxSamplesPerPixel = static_cast<int>(state.range(0));
  SimulationReport report;
  for (auto _ : state) benchmark::DoNotOptimize(simulate(*lum, spec, &report));
  state.SetItemsProcessed(state.iterations() *
                          static_cast<int64_t>(g.viewCount() * g.pixelsPerView()) *
                          report.samplesPerPixel);
  state.counters["relative_error"] = report.relativeError;
}
BENCHMARK(BM_SimulateProjector5x5ViewsMonteCarlo)
    ->Arg(64)
    ->Arg(256)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace luxfield
