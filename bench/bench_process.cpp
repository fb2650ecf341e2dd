// Processing a real-size capture: 9 x 7 views of Setup B, 2 slides per view, 3
// exposures per slide (378 camera images of 2000 x 2000, 8-bit PNG), 300 x 300 output. The
// capture is written once by the camera simulator into bench/data/ (a few minutes; kept for the
// next run) and then processed: response recovery, HDR merge with dark frames, rectification,
// downsampling and assembly.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "bench_data.h"
#include "luxfield/acquire/camerasim.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/process/capture.h"
#include "luxfield/util/progress.h"

namespace luxfield {
namespace fs = std::filesystem;

static fs::path captureDir() {
  const fs::path dir = benchDataDir() / "capture_b_9x7_2000";
  if (fs::exists(dir / "capture.json")) return dir;
  fs::remove_all(dir);
  const auto lum = makeLuminaire("maglite");
  SimulationSpec sim;
  sim.setup = Setup::B;
  LightFieldGeometry& g = sim.geometry;
  g.Nu = 9;
  g.Nv = 7;
  g.du = g.dv = 5.068e-3 / 4;  // the paper's dual filter
  g.zS = 0.02;
  g.d = 0.75;
  g.W = g.H = 300;
  g.ds = g.dt = g.du;  // window shift 1 pixel per view
  g.sw = g.sh = 1;
  sim.maxSamplesPerPixel = 16;  // the measurement's accuracy is not what is timed here
  CameraSimSpec cam;
  cam.width = cam.height = 2000;
  cam.oversample = 1;
  writeSimulatedCapture(*lum, sim, cam, dir);
  return dir;
}

static void BM_ProcessSetupB9x7Views2000px(benchmark::State& state) {
  const fs::path dir = captureDir();
  setQuiet(true);
  ProcessReport rep;
  for (auto _ : state) {
    const CaptureSpec spec = readCapture(dir);
    benchmark::DoNotOptimize(processCapture(spec, {}, &rep));
  }
  state.SetItemsProcessed(state.iterations() * rep.images);  // camera images per second
  state.counters["images"] = rep.images;
  state.counters["camera_Mpx_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * rep.images * 4.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProcessSetupB9x7Views2000px)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace luxfield
