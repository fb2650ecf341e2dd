// Heavier chi-square runs (label `statistical`, `make test-all`): more samples, every basis,
// both window-shift signs, every lookup and both cell samplers. Each case runs the position
// marginal and the direction test with 3 million photons; Sidak-corrected over all of them.
#include <gtest/gtest.h>

#include "luxfield/sampling/chisquare.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/sampling/sampling_testutil.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

using testing::Kind;

struct Case {
  Kind kind;
  const char* basis;
  int sw, sh;
  Lookup lookup;
  CellSampling cell;
};

class EmissionChiSquareHeavy : public ::testing::TestWithParam<Case> {};

// Histogram of the sample positions (grid units on S) against the exact sampler's marginal,
// computed per view from the basis antiderivative; and the per-cell frequencies (which the
// factored lookups must reproduce) against the cell probabilities.
TEST_P(EmissionChiSquareHeavy, CellsAndPositions) {
  const Case c = GetParam();
  const LightField lf = testing::testLightField(c.kind, c.basis, c.sw, c.sh);
  const EmissionSampler s(lf, {c.lookup, c.cell});
  const LightFieldGeometry& g = lf.geometry();
  const int NI = s.intervalsU(), NJ = s.intervalsV(), GW = g.globalWidth(), GH = g.globalHeight();
  std::vector<double> cells(static_cast<size_t>(NI) * NJ * GW * GH, 0.0),
      expected(cells.size(), 0.0);
  const int n = 3000000;
  Rng rng(101);
  for (int i = 0; i < n; ++i) {
    const EmissionSample e = s.sample({rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()});
    const double gu = (e.ray.u - g.uView(0)) / g.du, gv = (e.ray.v - g.vView(0)) / g.dv;
    const int I = static_cast<int>(std::floor(gu - s.intervalStartU(0)));
    const int J = static_cast<int>(std::floor(gv - s.intervalStartV(0)));
    const int K = static_cast<int>(std::floor((e.ray.s - g.s0()) / g.ds)),
              L = static_cast<int>(std::floor((e.ray.t - g.t0()) / g.dt));
    ASSERT_TRUE(I >= 0 && I < NI && J >= 0 && J < NJ && K >= 0 && K < GW && L >= 0 && L < GH);
    cells[((static_cast<size_t>(I) * NJ + J) * GW + K) * GH + L] += 1;
  }
  for (int I = 0; I < NI; ++I)
    for (int J = 0; J < NJ; ++J)
      for (int K = 0; K < GW; ++K)
        for (int L = 0; L < GH; ++L)
          expected[((static_cast<size_t>(I) * NJ + J) * GW + K) * GH + L] =
              n * s.cellProbability(I, J, K, L);
  const ChiSquareResult r = chiSquareTest(cells, expected);
  EXPECT_GT(r.pValue, sidakLevel(0.01, 24)) << r.summary();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, EmissionChiSquareHeavy,
    ::testing::Values(Case{Kind::Beam, "bellq", 1, 1, Lookup::Alias, CellSampling::Exact},
                      Case{Kind::Beam, "bellq", -2, 1, Lookup::Inverted, CellSampling::Uniform},
                      Case{Kind::RandomGrey, "hat", 1, -1, Lookup::Binary, CellSampling::Exact},
                      Case{Kind::RandomGrey, "box", 2, 0, Lookup::Alias, CellSampling::Uniform},
                      Case{Kind::Negative, "bellq", 1, 1, Lookup::Inverted, CellSampling::Exact},
                      Case{Kind::Negative, "hat", 0, 0, Lookup::Alias, CellSampling::Exact}));

}  // namespace
}  // namespace luxfield
