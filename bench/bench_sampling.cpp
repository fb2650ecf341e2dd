// The emission sampler (issue 6): table build time for the paper's light field (41 x 41 views of
// 150 x 100 pixels; the paper needed 2 minutes for a 32 x 32 x 128 x 128 table on a 1 GHz
// Pentium III), and nanoseconds per photon from 8 x 8 views of 32 x 32 pixels up to the paper's
// size, for the three lookups and both ways of sampling inside a cell; the views layout with
// batched emission (issue 20) beside the cell table, and the resident memory of the paper's
// light field and its table in compact form.
#include <benchmark/benchmark.h>

#include <fstream>
#include <map>
#include <memory>
#include <unistd.h>

#include "luxfield/lightfield/synthetic.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/util/rng.h"
#include "paper_geometry.h"

namespace luxfield {
namespace {

// Light field sizes: (views per axis, window W, H); the last is the paper's.
struct Size {
  int views, W, H;
};
constexpr Size kSizes[] = {{8, 32, 32}, {16, 64, 64}, {24, 100, 80}, {41, 150, 100}};

const LightField& lightField(int index) {
  static std::map<int, std::unique_ptr<LightField>> cache;
  auto& slot = cache[index];
  if (!slot) {
    const Size s = kSizes[index];
    LightFieldGeometry g = paperGeometry(s.views);
    g.W = s.W;
    g.H = s.H;
    // A wide beam over the whole S extent, so every cell is used.
    const double aperture = 0.5 * s.views * g.du;
    slot = std::make_unique<LightField>(makeSpanLightField(g, {}, beamCoefficients(aperture, 0.3, g.d)));
  }
  return *slot;
}

void tableBuild(benchmark::State& state, Lookup lookup) {
  const LightField& lf = lightField(3);
  size_t cells = 0;
  for (auto _ : state) {
    const EmissionSampler s(lf, {lookup, CellSampling::Exact});
    cells = s.cellCount();
    benchmark::DoNotOptimize(s.proposalFlux());
  }
  state.counters["cells"] = static_cast<double>(cells);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(cells));
}

// The current resident set (bytes), from /proc/self/statm.
double residentBytes() {
  std::ifstream in("/proc/self/statm");
  double pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<double>(sysconf(_SC_PAGESIZE));
}

const EmissionSampler& sampler(int size, SamplerOptions o) {
  static std::map<std::tuple<int, int, int, int>, std::unique_ptr<EmissionSampler>> samplers;
  auto& s = samplers[{size, static_cast<int>(o.lookup), static_cast<int>(o.cell), static_cast<int>(o.layout)}];
  if (!s) s = std::make_unique<EmissionSampler>(lightField(size), o);
  return *s;
}

// Batches of 4096 photons; the time per photon.
void batchPhotons(benchmark::State& state, SamplerOptions o) {
  const EmissionSampler& s = sampler(static_cast<int>(state.range(0)), o);
  constexpr size_t kBatch = 4096;
  std::vector<Uniform4> u(kBatch);
  std::vector<EmissionSample> out(kBatch);
  Rng rng(1);
  for (auto _ : state) {
    state.PauseTiming();
    for (Uniform4& x : u) x = {rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()};
    state.ResumeTiming();
    s.sample(u, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["cells"] = static_cast<double>(s.cellCount());
  state.counters["table_bytes_per_cell"] = static_cast<double>(s.memoryBytes()) / static_cast<double>(s.cellCount());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(kBatch));
}

void photons(benchmark::State& state, Lookup lookup, CellSampling cell) {
  const EmissionSampler* s = &sampler(static_cast<int>(state.range(0)), {lookup, cell, TableLayout::Cells});
  Rng rng(1);
  for (auto _ : state) {
    const EmissionSample e = s->sample(Uniform4{rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()});
    benchmark::DoNotOptimize(e.power);
  }
  state.counters["cells"] = static_cast<double>(s->cellCount());
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

static void BM_TableBuildPaperAlias(benchmark::State& s) { tableBuild(s, Lookup::Alias); }
static void BM_TableBuildPaperInverted(benchmark::State& s) { tableBuild(s, Lookup::Inverted); }
static void BM_TableBuildPaperBinary(benchmark::State& s) { tableBuild(s, Lookup::Binary); }
BENCHMARK(BM_TableBuildPaperAlias)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TableBuildPaperInverted)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_TableBuildPaperBinary)->Unit(benchmark::kMillisecond)->Iterations(3);

// Argument: the size index (0: 8x8 views of 32x32 px ... 3: the paper's 41x41 of 150x100).
static void BM_PhotonAliasExact(benchmark::State& s) { photons(s, Lookup::Alias, CellSampling::Exact); }
static void BM_PhotonInvertedExact(benchmark::State& s) { photons(s, Lookup::Inverted, CellSampling::Exact); }
static void BM_PhotonBinaryExact(benchmark::State& s) { photons(s, Lookup::Binary, CellSampling::Exact); }
static void BM_PhotonAliasUniform(benchmark::State& s) { photons(s, Lookup::Alias, CellSampling::Uniform); }
static void BM_PhotonInvertedUniform(benchmark::State& s) { photons(s, Lookup::Inverted, CellSampling::Uniform); }
static void BM_PhotonBinaryUniform(benchmark::State& s) { photons(s, Lookup::Binary, CellSampling::Uniform); }
BENCHMARK(BM_PhotonAliasExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonInvertedExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonBinaryExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonAliasUniform)->DenseRange(0, 3);
BENCHMARK(BM_PhotonInvertedUniform)->DenseRange(0, 3);
BENCHMARK(BM_PhotonBinaryUniform)->DenseRange(0, 3);

// Issue 20: the views layout, photons in batches of 4096 (every emitter's path), beside the cell
// table's exact sampling in the same batches (today's path: one photon after another).
static void BM_PhotonBatchViewsExact(benchmark::State& s) { batchPhotons(s, {Lookup::Alias, CellSampling::Exact, TableLayout::Views}); }
static void BM_PhotonBatchCellsExact(benchmark::State& s) { batchPhotons(s, {Lookup::Alias, CellSampling::Exact, TableLayout::Cells}); }
BENCHMARK(BM_PhotonBatchViewsExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonBatchCellsExact)->DenseRange(0, 3);

// Issue 20: the paper's light field (41 x 41 views of 150 x 100) and its emission table, resident:
// the growth of the resident set from before the light field is made to after the table is built,
// with the coefficients as `storage` and the table in `layout`.
void paperResident(benchmark::State& state, StorageKind storage, TableLayout layout) {
  for (auto _ : state) {
    LightFieldGeometry g = paperGeometry(41);
    const double aperture = 0.5 * 41 * g.du;
    const double before = residentBytes();
    const LightField lf = makeSpanLightField(g, {}, beamCoefficients(aperture, 0.3, g.d), storage);
    const double afterField = residentBytes();
    const EmissionSampler s(lf, {Lookup::Alias, CellSampling::Exact, layout});
    const double after = residentBytes();
    state.counters["resident_MB"] = (after - before) / 1e6;
    state.counters["field_resident_MB"] = (afterField - before) / 1e6;
    state.counters["field_MB"] = static_cast<double>(lf.memoryBytes()) / 1e6;
    state.counters["table_MB"] = static_cast<double>(s.memoryBytes()) / 1e6;
    state.counters["table_bytes_per_cell"] = static_cast<double>(s.memoryBytes()) / static_cast<double>(s.cellCount());
    // The storage's error: the largest coefficient error relative to the peak.
    const LightField exact = makeSpanLightField(g, {}, beamCoefficients(aperture, 0.3, g.d));
    double peak = 0, err = 0;
    for (int n = 0; n < g.Nv; n += 4)
      for (int m = 0; m < g.Nu; m += 4)
        for (int j = 0; j < g.H; ++j)
          for (int k = 0; k < g.W; ++k) {
            const Color a = exact.E(m, n, k, j), b = lf.E(m, n, k, j);
            for (size_t c = 0; c < 3; ++c) {
              peak = std::max(peak, std::abs(a[c]));
              err = std::max(err, std::abs(a[c] - b[c]));
            }
          }
    state.counters["max_error_of_peak"] = err / peak;
  }
}
static void BM_PaperResidentHalfViews(benchmark::State& s) { paperResident(s, StorageKind::Half, TableLayout::Views); }
static void BM_PaperResidentRgbeViews(benchmark::State& s) { paperResident(s, StorageKind::SignedRgbe, TableLayout::Views); }
static void BM_PaperResidentFloat32Cells(benchmark::State& s) { paperResident(s, StorageKind::Float32, TableLayout::Cells); }
BENCHMARK(BM_PaperResidentHalfViews)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperResidentRgbeViews)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperResidentFloat32Cells)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace luxfield
