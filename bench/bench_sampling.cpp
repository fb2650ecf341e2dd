// The emission sampler: table build time for the paper's light field (41 x 41 views of
// 150 x 100 pixels; the paper needed 2 minutes for a 32 x 32 x 128 x 128 table on a 1 GHz
// Pentium III), and nanoseconds per photon from 8 x 8 views of 32 x 32 pixels up to the paper's
// size, for the three lookups and both ways of sampling inside a cell; the views layout with
// batched emission beside the cell table, and the resident memory of the paper's
// light field and its table in compact form.
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <fstream>
#include <map>
#include <memory>

#include "luxfield/lightfield/synthetic.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/util/buffer.h"
#include "luxfield/util/rng.h"
#include "paper_geometry.h"

namespace luxfield {
namespace {

// Light field sizes: (views per axis, window W, H); the last is the paper's.
struct Size {
  int views, W, H;
};
constexpr Size kSizes[] = {{8, 32, 32}, {16, 64, 64}, {24, 100, 80}, {41, 150, 100}};

const LightField& lightField(int index, StorageKind storage = StorageKind::Float32) {
  static std::map<std::pair<int, int>, std::unique_ptr<LightField>> cache;
  auto& slot = cache[{index, static_cast<int>(storage)}];
  if (!slot) {
    const Size s = kSizes[index];
    LightFieldGeometry g = paperGeometry(s.views);
    g.W = s.W;
    g.H = s.H;
    // A wide beam over the whole S extent, so every cell is used.
    const double aperture = 0.5 * s.views * g.du;
    slot = std::make_unique<LightField>(
        makeSpanLightField(g, {}, beamCoefficients(aperture, 0.3, g.d), storage));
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

const EmissionSampler& sampler(int size, SamplerOptions o,
                               StorageKind storage = StorageKind::Float32) {
  static std::map<std::tuple<int, int, int, int, int>, std::unique_ptr<EmissionSampler>> samplers;
  auto& s = samplers[{size, static_cast<int>(o.lookup), static_cast<int>(o.cell),
                      static_cast<int>(o.layout), static_cast<int>(storage)}];
  if (!s) s = std::make_unique<EmissionSampler>(lightField(size, storage), o);
  return *s;
}

// Batches of 4096 photons; the time per photon.
void batchPhotons(benchmark::State& state, SamplerOptions o,
                  StorageKind storage = StorageKind::Float32) {
  const EmissionSampler& s = sampler(static_cast<int>(state.range(0)), o, storage);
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
  state.counters["table_bytes_per_cell"] =
      static_cast<double>(s.memoryBytes()) / static_cast<double>(s.cellCount());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(kBatch));
}

void photons(benchmark::State& state, Lookup lookup, CellSampling cell) {
  const EmissionSampler* s =
      &sampler(static_cast<int>(state.range(0)), {lookup, cell, TableLayout::Cells});
  Rng rng(1);
  for (auto _ : state) {
    const EmissionSample e =
        s->sample(Uniform4{rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()});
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
static void BM_PhotonAliasExact(benchmark::State& s) {
  photons(s, Lookup::Alias, CellSampling::Exact);
}
static void BM_PhotonInvertedExact(benchmark::State& s) {
  photons(s, Lookup::Inverted, CellSampling::Exact);
}
static void BM_PhotonBinaryExact(benchmark::State& s) {
  photons(s, Lookup::Binary, CellSampling::Exact);
}
static void BM_PhotonAliasUniform(benchmark::State& s) {
  photons(s, Lookup::Alias, CellSampling::Uniform);
}
static void BM_PhotonInvertedUniform(benchmark::State& s) {
  photons(s, Lookup::Inverted, CellSampling::Uniform);
}
static void BM_PhotonBinaryUniform(benchmark::State& s) {
  photons(s, Lookup::Binary, CellSampling::Uniform);
}
BENCHMARK(BM_PhotonAliasExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonInvertedExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonBinaryExact)->DenseRange(0, 3);
BENCHMARK(BM_PhotonAliasUniform)->DenseRange(0, 3);
BENCHMARK(BM_PhotonInvertedUniform)->DenseRange(0, 3);
BENCHMARK(BM_PhotonBinaryUniform)->DenseRange(0, 3);

// The views layout, photons in batches of 4096 (every emitter's path), beside the cell
// table's exact sampling in the same batches (today's path: one photon after another).
static void BM_PhotonBatchViewsExact(benchmark::State& s) {
  batchPhotons(s, {Lookup::Alias, CellSampling::Exact, TableLayout::Views});
}
static void BM_PhotonBatchCellsExact(benchmark::State& s) {
  batchPhotons(s, {Lookup::Alias, CellSampling::Exact, TableLayout::Cells});
}
BENCHMARK(BM_PhotonBatchViewsExact)->DenseRange(0, 3);
// The same with the coefficients in half floats, the storage a light field file gets by default.
static void BM_PhotonBatchViewsExactHalf(benchmark::State& s) {
  batchPhotons(s, {Lookup::Alias, CellSampling::Exact, TableLayout::Views}, StorageKind::Half);
}
BENCHMARK(BM_PhotonBatchViewsExactHalf)->Arg(3);

// What bounds the batched emission (docs/PERFORMANCE.md): the machine's
// memory latency, by pointer chases through 512 MB in 1 to 32 independent chains (ns a load;
// with enough chains, the most lines the core keeps in flight), and the sampler's memory pattern
// alone, without its arithmetic: per photon 2 random lines (the row table's alias entry), 4
// consecutive ones (the row's block table), 2 consecutive ones (the block's coefficients) and
// 3 random ones (the overlapping views' coefficients), each level's address from the data the
// level before it read, in groups of 32 photons prefetched level by level as sampleViews does,
// over arrays of the paper's sizes (16, 26 and 354 MB).
static void BM_MemoryChase(benchmark::State& state) {
  const size_t lines = (size_t{512} << 20) / 64, chains = static_cast<size_t>(state.range(0));
  Buffer<uint64_t> a;
  a.allocate(lines * 8);
  std::vector<uint32_t> order(lines);
  for (size_t i = 0; i < lines; ++i) order[i] = static_cast<uint32_t>(i);
  Rng rng(3);
  for (size_t i = lines; i-- > 1;)
    std::swap(order[i],
              order[static_cast<size_t>(rng.uniform() * static_cast<double>(i + 1)) % (i + 1)]);
  for (size_t i = 0; i < lines; ++i) a[size_t{order[i]} * 8] = size_t{order[(i + 1) % lines]} * 8;
  std::vector<uint64_t> p(chains);
  for (size_t c = 0; c < chains; ++c) p[c] = size_t{order[lines / chains * c]} * 8;
  const size_t steps = 1000000 / chains;
  for (auto _ : state) {
    for (size_t s = 0; s < steps; ++s)
      for (size_t c = 0; c < chains; ++c) p[c] = a[p[c]];
    benchmark::DoNotOptimize(p.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(steps * chains));
  state.counters["ns_per_load"] =
      benchmark::Counter(static_cast<double>(state.iterations() * steps * chains),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_MemoryChase)->Arg(1)->Arg(8)->Arg(24)->Unit(benchmark::kMillisecond);

static void BM_MemoryEmissionPatternPaper(benchmark::State& state) {
  constexpr size_t kA = size_t{16} << 17, kB = size_t{26} << 17,
                   kC = size_t{354} << 17;  // 8-byte words
  auto filled = [](size_t n) {
    Buffer<uint64_t> b;
    b.allocate(n);
    for (size_t i = 0; i < n; ++i) b[i] = i * 0x9E3779B97F4A7C15ull;
    return b;
  };
  const Buffer<uint64_t> a1 = filled(kA), a2 = filled(kA), b = filled(kB), c = filled(kC);
  auto mix = [](uint64_t x) {
    x ^= x >> 31;
    x *= 0xbf58476d1ce4e5b9ull;
    return x ^ (x >> 29);
  };
  constexpr size_t kGroup = 32, kPhotons = 1 << 18;
  uint64_t acc = 1, st[kGroup];
  for (auto _ : state) {
    for (size_t base = 0; base < kPhotons; base += kGroup) {
      for (size_t i = 0; i < kGroup; ++i) {
        st[i] = mix(acc + base + i);
        __builtin_prefetch(&a1[(st[i] % kA) & ~7ull]);
        __builtin_prefetch(&a2[(st[i] % kA) & ~7ull]);
      }
      for (size_t i = 0; i < kGroup; ++i) {
        const size_t k = (st[i] % kA) & ~7ull;
        st[i] = mix(a1[k] + a2[k]);
        const size_t o = st[i] % (kB - 32);
        for (size_t l = 0; l < 4; ++l) __builtin_prefetch(&b[o + 8 * l]);
      }
      for (size_t i = 0; i < kGroup; ++i) {
        const size_t o = st[i] % (kB - 32);
        st[i] = mix(b[o] + b[o + 9] + b[o + 17]);
        const size_t q = st[i] % (kC - 16);
        __builtin_prefetch(&c[q]);
        __builtin_prefetch(&c[q + 8]);
      }
      for (size_t i = 0; i < kGroup; ++i) {
        const size_t q = st[i] % (kC - 16);
        st[i] = mix(c[q] + c[q + 8]);
        for (uint64_t l = 0; l < 3; ++l) __builtin_prefetch(&c[mix(st[i] + l) % kC]);
      }
      for (size_t i = 0; i < kGroup; ++i)
        for (uint64_t l = 0; l < 3; ++l) acc += c[mix(st[i] + l) % kC];
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(kPhotons));
}
BENCHMARK(BM_MemoryEmissionPatternPaper)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PhotonBatchCellsExact)->DenseRange(0, 3);

// The paper's light field (41 x 41 views of 150 x 100) and its emission table, resident:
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
    state.counters["table_bytes_per_cell"] =
        static_cast<double>(s.memoryBytes()) / static_cast<double>(s.cellCount());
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
static void BM_PaperResidentHalfViews(benchmark::State& s) {
  paperResident(s, StorageKind::Half, TableLayout::Views);
}
static void BM_PaperResidentRgbeViews(benchmark::State& s) {
  paperResident(s, StorageKind::SignedRgbe, TableLayout::Views);
}
static void BM_PaperResidentFloat32Cells(benchmark::State& s) {
  paperResident(s, StorageKind::Float32, TableLayout::Cells);
}
BENCHMARK(BM_PaperResidentHalfViews)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperResidentRgbeViews)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PaperResidentFloat32Cells)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace luxfield
