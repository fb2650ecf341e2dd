// The cloister at 1280 x 720 lit by the bike light (its light field, simulated in setup A
// with 17 x 9 views, as a measurement would give it): photons emitted and traced per second, and
// the photon-map render time, with the image's error over 16 x 9 regions against a converged
// path-traced reference: 160 x 90 pixels (10 x 10 per region), two independent halves of 24,576
// samples per pixel each (seeds 7 and 8; 0.7 G paths, 13 to 26 minutes here the first time, then
// kept in the benchmark data folder under the light field's hash). The halves' difference gives
// the reference's own error.
// The paper needed 30 minutes on a 1 GHz Pentium III.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include <fmt/core.h>

#include "bench_data.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/render/pathtracer.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/hash.h"
#include "luxfield/util/progress.h"

namespace luxfield {
namespace {

// The bike light's light field, simulated once and kept in the benchmark data folder (beside
// this build's executable, so another build, a worktree of older code say, makes its own).
std::filesystem::path bikeLightField() {
  const std::filesystem::path p = benchDataDir() / "cloister_bike.lf.exr";
  if (std::filesystem::exists(p)) return p;
  SimulationSpec sim;
  LightFieldGeometry& g = sim.geometry;
  g.zS = 0.02;
  g.d = 0.035;
  g.Nu = 17;
  g.Nv = 9;
  g.du = g.dv = 3e-3;
  g.W = g.H = 80;
  g.ds = g.dt = 0.5e-3;
  g.sw = g.sh = 6;
  sim.maxSamplesPerPixel = 64;
  OutputBatch out;  // complete or absent
  writeLightField(out.stage(p), simulate(*makeLuminaire("bike-light"), sim));
  out.commitAll();
  return p;
}

// A hash of a file's bytes: the reference is path traced from the light field in that file, so
// its name carries the file's hash, and a light field written by other code gets its own.
uint64_t fileHash(const std::filesystem::path& p) {
  const std::string bytes = readTextFile(p);  // read as binary
  return hashBytes(bytes.data(), bytes.size(), 0);
}

std::unique_ptr<Scene> cloisterScene(int w, int h) {
  const nlohmann::json j = {
      {"camera",
       {{"eye", {2.0, 1.7, 2.0}}, {"target", {17, 1.2, 3.4}}, {"fov", 60}, {"resolution", {w, h}}}},
      {"materials", {{"stone", {{"type", "diffuse"}, {"albedo", {0.7, 0.66, 0.6}}}}}},
      {"shapes", {{{"type", "cloister"}, {"material", "stone"}}}},
      {"lights",
       {{{"type", "lightfield"},
         {"file", bikeLightField().string()},
         {"transform", {{"position", {2.2, 1.0, 2.2}}, {"aim", {12, 0.0, 3.0}}}}}}}};
  return parseScene(j, ".", "bench");
}

// One half of the reference, rendered once and kept.
Image cachedReference(uint64_t seed) {
  constexpr int kSpp = 24576;
  const std::filesystem::path p =
      benchDataDir() /
      fmt::format("cloister_bike_ref_rh_transparent_lf{:016x}_160x90_{}spp_seed{}.exr",
                  fileHash(bikeLightField()), kSpp, seed);
  if (std::filesystem::exists(p)) return readExr(p);
  auto scene = cloisterScene(160, 90);
  const Image img = renderPath(*scene, {.spp = kSpp, .seed = seed});
  OutputBatch out;
  writeExr(out.stage(p), img);
  out.commitAll();
  return img;
}

}  // namespace

static void BM_PhotonMapCloisterBikeLight1280x720(benchmark::State& state) {
  setQuiet(true);
  // LUXFIELD_BENCH_TIME_ONLY=1: the render's time and stages alone, without the reference (which
  // takes about 26 minutes to path trace the first time): for profiling (perf record).
  const bool timeOnly = std::getenv("LUXFIELD_BENCH_TIME_ONLY") != nullptr;
  const Image reference = timeOnly ? Image(160, 90, 3) : cachedReference(7),
              reference2 = timeOnly ? Image(160, 90, 3) : cachedReference(8);
  auto scene = cloisterScene(1280, 720);
  PhotonRenderOptions o;
  // Direct light from the direct map: the paper's choice for highly directional sources.
  // 6 M quasi-random direct photons (PhotonNumbers::QuasiRandom: Owen-scrambled Sobol), k = 32
  // with the epanechnikov kernel (which reads such evenly spread photons without bias, where the
  // box reads them about 1 / (2k) low), within 1 cm, and 4 M global photons: worst region 0.86-1.78
  // % at five seeds, where 8 M random photons with the box gave 1.91-2.66 % (with 2 M and k = 64
  // the direct map's blur left +8 % beside the lit column; without the 1 cm the k-nearest discs
  // in the dark beside it read up to 4 % too bright; with 1 M global photons the dim faces lit
  // only indirectly read 2-3 % dark: docs/PERFORMANCE.md).
  o.photons = {.direct = 6000000, .global = 4000000, .caustic = 0};
  o.photonNumbers = PhotonNumbers::QuasiRandom;
  o.density.kernel = DensityKernel::Epanechnikov;
  o.directRadius = 0.01;
  o.spp = 1;
  o.gatherRays = 32;
  o.density.k = 32;
  o.direct = DirectMode::Map;
  // LUXFIELD_BENCH_SEED=N: another photon and camera sample set, to see how much of a region's
  // error is the noise of one set.
  if (const char* seed = std::getenv("LUXFIELD_BENCH_SEED")) o.seed = std::stoull(seed);
  // LUXFIELD_BENCH_DIRECT_PHOTONS=N, LUXFIELD_BENCH_PHOTON_NUMBERS=random,
  // LUXFIELD_BENCH_KERNEL=box: the eleventh session's setting (8000000, random, box), to compare
  // in one run.
  if (const char* n = std::getenv("LUXFIELD_BENCH_DIRECT_PHOTONS"))
    o.photons.direct = std::stoll(n);
  if (const char* numbers = std::getenv("LUXFIELD_BENCH_PHOTON_NUMBERS"))
    o.photonNumbers = parsePhotonNumbers(numbers);
  if (const char* k = std::getenv("LUXFIELD_BENCH_KERNEL"))
    o.density.kernel = parseDensityKernel(k);
  PhotonRenderStats stats;
  Image img;
  for (auto _ : state) img = renderPhotonMap(*scene, o, &stats);
  writeExr(benchDataDir() / "cloister_photonmap_last.exr", img);  // to look at
  if (timeOnly) {
    state.counters["emit_s"] = stats.emitSeconds;
    state.counters["precompute_s"] = stats.precomputeSeconds;
    state.counters["render_s"] = stats.renderSeconds;
    return;
  }
  // Regions of 80 x 80 pixels (10 x 10 of the reference); those with at least 5 % of the
  // brightest region's light. The reference is the mean of its halves, its own error per region
  // half their difference. Where that exceeds 1 % the reference has not converged there (say, a
  // rare path with a huge weight in one half) and the region is counted apart
  // (unconverged_regions, with the photon map's error against each half), not judged.
  std::vector<double> a(16 * 9, 0), b(16 * 9, 0), c(16 * 9, 0);
  for (int y = 0; y < 720; ++y)
    for (int x = 0; x < 1280; ++x)
      a[static_cast<size_t>(y / 80) * 16 + x / 80] += img.at(x, y, 1) / 16.0;
  for (int y = 0; y < 90; ++y)
    for (int x = 0; x < 160; ++x) {
      b[static_cast<size_t>(y / 10) * 16 + x / 10] += 4 * reference.at(x, y, 1);
      c[static_cast<size_t>(y / 10) * 16 + x / 10] += 4 * reference2.at(x, y, 1);
    }
  const double peak = *std::max_element(b.begin(), b.end());
  double worst = 0, mean = 0, refWorst = 0, refMean = 0;
  int n = 0, unconverged = 0;
  const bool verbose = std::getenv("LUXFIELD_BENCH_VERBOSE") != nullptr;
  for (size_t i = 0; i < a.size(); ++i)
    if (b[i] > 0.05 * peak) {
      const double ref = 0.5 * (b[i] + c[i]);
      const double e = std::abs(a[i] / ref - 1), r = 0.5 * std::abs(c[i] / b[i] - 1);
      if (verbose)
        fmt::print(stderr,
                   "region {:3d} (row {}, column {}): reference {:.4g} (halves {:.4g} {:.4g}, "
                   "+-{:.2f} %), photon map {:+.2f} %\n",
                   i, i / 16, i % 16, ref, b[i], c[i], 100 * r, 100 * (a[i] / ref - 1));
      if (r > 0.01) {
        ++unconverged;
        fmt::print(stderr,
                   "region {} (row {}, column {}): reference not converged (halves differ by "
                   "{:.1f} %); photon map "
                   "{:+.1f} % / {:+.1f} % against the halves\n",
                   i, i / 16, i % 16, 100 * std::abs(c[i] / b[i] - 1), 100 * (a[i] / b[i] - 1),
                   100 * (a[i] / c[i] - 1));
        continue;
      }
      worst = std::max(worst, e);
      mean += e;
      refWorst = std::max(refWorst, r);
      refMean += r;
      ++n;
    }
  state.counters["unconverged_regions"] = unconverged;
  state.counters["ref_err_mean_pct"] = 100 * refMean / std::max(1, n);
  state.counters["ref_err_worst_pct"] = 100 * refWorst;
  state.counters["photons_per_s"] = static_cast<double>(stats.emitted) / stats.emitSeconds;
  state.counters["emit_s"] = stats.emitSeconds;
  state.counters["precompute_s"] = stats.precomputeSeconds;
  state.counters["render_s"] = stats.renderSeconds;
  state.counters["regions"] = n;
  state.counters["region_err_mean_pct"] = 100 * mean / std::max(1, n);
  state.counters["region_err_worst_pct"] = 100 * worst;
}
BENCHMARK(BM_PhotonMapCloisterBikeLight1280x720)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace luxfield
