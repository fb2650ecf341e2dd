// Bases, duals and printable filters.
#include <benchmark/benchmark.h>

#include "luxfield/basis/dual.h"
#include "luxfield/basis/filters.h"
#include "luxfield/util/rng.h"

namespace luxfield {

static void BM_BellqEval(benchmark::State& state) {
  const Basis1D b = makeBasis("bellq");
  Rng rng(1);
  std::vector<double> xs(4096);
  for (double& x : xs) x = 2.4 * rng.uniform() - 1.2;
  for (auto _ : state)
    for (double x : xs) benchmark::DoNotOptimize(b(x));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(xs.size()));
}
BENCHMARK(BM_BellqEval);

static void BM_DualEval(benchmark::State& state) {
  const BasisPair p = makeBasisPair("bellq");
  Rng rng(1);
  std::vector<double> xs(4096);
  for (double& x : xs) x = 4.4 * rng.uniform() - 2.2;
  for (auto _ : state)
    for (double x : xs) benchmark::DoNotOptimize(p.dual.phiDual(x));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(xs.size()));
}
BENCHMARK(BM_DualEval);

static void BM_SolveDual(benchmark::State& state) {
  const Basis1D b = makeBasis("bellq");
  for (auto _ : state) benchmark::DoNotOptimize(solveDual(b));
}
BENCHMARK(BM_SolveDual)->Unit(benchmark::kMillisecond);

// The print-ready slides of a 30 mm dual filter at 1016 dpi (1200 x 1200 pixels).
static void BM_FilterSlides30mm1016dpi(benchmark::State& state) {
  const BasisPair p = makeBasisPair("bellq");
  for (auto _ : state)
    benchmark::DoNotOptimize(makeFilterSlides(p, {.dualWidth = 0.03, .dpi = 1016}));
}
BENCHMARK(BM_FilterSlides30mm1016dpi)->Unit(benchmark::kMillisecond);

}  // namespace luxfield
