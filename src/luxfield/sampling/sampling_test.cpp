#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "luxfield/image/metrics.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/sampling/chisquare.h"
#include "luxfield/sampling/distribution.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/sampling/sampling_testutil.h"
#include "luxfield/sampling/splat.h"
#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

using testing::Kind;
using testing::testLightField;

// Every chi-square test in this file at an overall level of 1 %.
const double kLevel = sidakLevel(0.01, 32);

TEST(ChiSquare, IncompleteGammaKnownValues) {
  for (double x : {0.1, 1.0, 3.0, 10.0, 40.0}) {
    EXPECT_NEAR(regularizedGammaQ(1, x), std::exp(-x),
                1e-13 * std::max(1.0, std::exp(-x)) + 1e-300);
    EXPECT_NEAR(regularizedGammaQ(0.5, x), std::erfc(std::sqrt(x)), 1e-12);
  }
  // Q(3, x) = e^-x (1 + x + x^2 / 2).
  for (double x : {0.5, 2.0, 7.0})
    EXPECT_NEAR(regularizedGammaQ(3, x), std::exp(-x) * (1 + x + x * x / 2), 1e-13);
}

TEST(ChiSquare, AcceptsTheTruthAndRejectsABias) {
  Rng rng(3);
  const int bins = 50, n = 100000;
  std::vector<double> observed(bins, 0), expected(bins, static_cast<double>(n) / bins),
      biased(bins, 0);
  for (int i = 0; i < n; ++i) {
    observed[static_cast<size_t>(rng.uniform() * bins)] += 1;
    const double u = rng.uniform();
    biased[static_cast<size_t>(std::pow(u, 1.05) * bins)] += 1;  // 5 % off in the exponent
  }
  EXPECT_GT(chiSquareTest(observed, expected).pValue, kLevel);
  EXPECT_LT(chiSquareTest(biased, expected).pValue, 1e-6);
  // A sample where nothing is expected fails outright.
  expected[0] = 0;
  EXPECT_EQ(chiSquareTest(observed, expected).pValue, 0);
}

TEST(Distribution, ThreeLookupsSampleTheSameDistribution) {
  std::vector<double> w = {0.5, 0, 3, 1e-3, 2, 0, 0, 7, 0.25, 1};
  double total = 0;
  for (double x : w) total += x;
  for (Lookup lookup : {Lookup::Binary, Lookup::Inverted, Lookup::Alias}) {
    const Distribution1D dist(w, lookup);
    EXPECT_DOUBLE_EQ(dist.total(), total);
    Rng rng(5);
    const int n = 200000;
    std::vector<double> observed(w.size(), 0), expected(w.size()), remainder(10, 0);
    for (size_t i = 0; i < w.size(); ++i) {
      expected[i] = n * w[i] / total;
      EXPECT_NEAR(dist.pmf(static_cast<uint32_t>(i)), w[i] / total, 1e-15);
    }
    for (int i = 0; i < n; ++i) {
      const DiscreteSample s = dist.sample(rng.uniform());
      observed[s.index] += 1;
      ASSERT_GE(s.remainder, 0);
      ASSERT_LT(s.remainder, 1);
      if (s.index == 7) remainder[static_cast<size_t>(s.remainder * 10)] += 1;
    }
    const ChiSquareResult r = chiSquareTest(observed, expected);
    EXPECT_GT(r.pValue, kLevel) << toString(lookup) << ": " << r.summary();
    // The remainder is uniform within the chosen bin.
    std::vector<double> flat(10, observed[7] / 10);
    EXPECT_GT(chiSquareTest(remainder, flat).pValue, kLevel) << toString(lookup);
  }
}

TEST(Distribution, GuideTableAgreesWithBinarySearchAndBothInvert) {
  Rng rng(9);
  std::vector<double> w(1000);
  for (double& x : w) x = rng.uniform() < 0.3 ? 0 : rng.uniform();
  const Distribution1D binary(w, Lookup::Binary), guided(w, Lookup::Inverted);
  for (int i = 0; i < 20000; ++i) {
    const double u = rng.uniform();
    const DiscreteSample a = binary.sample(u), b = guided.sample(u);
    ASSERT_EQ(a.index, b.index);
    ASSERT_DOUBLE_EQ(a.remainder, b.remainder);
    ASSERT_GT(w[a.index], 0);
    ASSERT_NEAR(binary.invert(a.index, a.remainder), u, 1e-12);
  }
}

// An alias table built from the weights themselves (the views layout's, without a
// cumulative table). The probability each entry is chosen with, read off the table (its own
// share q_i / n plus (1 - q_j) / n from every entry j aliased to it), is its weight's share to
// float precision; a zero weight is never chosen; all-zero weights give the uniform distribution;
// and bad weights are refused.
TEST(Distribution, AnAliasTableFromTheWeightsChoosesEachInProportion) {
  Rng rng(13);
  std::vector<double> w(1900);
  for (double& x : w)
    x = rng.uniform() < 0.2 ? 0 : rng.uniform() * (rng.uniform() < 0.01 ? 1e4 : 1);
  std::vector<AliasEntry> table(w.size());
  const double total = buildAliasFromWeights(w, table);
  double sum = 0;
  for (double x : w) sum += x;
  EXPECT_DOUBLE_EQ(total, sum);
  auto chosen = [](const std::vector<AliasEntry>& t) {
    std::vector<double> p(t.size(), 0);
    for (size_t i = 0; i < t.size(); ++i) {
      p[i] += t[i].probability / static_cast<double>(t.size());
      p[t[i].alias] += (1 - static_cast<double>(t[i].probability)) / static_cast<double>(t.size());
    }
    return p;
  };
  const std::vector<double> p = chosen(table);
  for (size_t i = 0; i < w.size(); ++i) {
    ASSERT_NEAR(p[i], w[i] / sum, 1e-7 * (w[i] / sum) + 1e-12) << i;
    if (w[i] == 0) {
      ASSERT_EQ(p[i], 0) << i;
    }
  }
  for (int i = 0; i < 20000; ++i) ASSERT_GT(w[sampleAlias(table, rng.uniform()).index], 0);
  std::vector<double> zero(7, 0.0);
  std::vector<AliasEntry> uniform(zero.size());
  EXPECT_EQ(buildAliasFromWeights(zero, uniform), 0);
  for (double q : chosen(uniform)) EXPECT_NEAR(q, 1.0 / 7, 1e-15);
  const std::vector<double> bad = {1, -1};
  std::vector<AliasEntry> two(2);
  EXPECT_THROW(buildAliasFromWeights(bad, two), Error);
}

TEST(Distribution, RejectsBadWeights) {
  const std::vector<double> bad = {1, -1};
  EXPECT_THROW(Distribution1D(bad, Lookup::Alias), Error);
  const std::vector<double> nan = {1, std::nan("")};
  EXPECT_THROW(Distribution1D(nan, Lookup::Binary), Error);
  EXPECT_THROW(parseLookup("fast"), Error);
}

// ---- the emission sampler -------------------------------------------------------------------

std::array<double, 4> uniform4(Rng& rng) {
  return {rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()};
}

TEST(EmissionSampler, CellProbabilitiesAreThePapersQuarterSums) {
  const LightField lf = testLightField(Kind::RandomGrey);
  const EmissionSampler s(lf, {Lookup::Binary, CellSampling::Uniform});
  const LightFieldGeometry& g = lf.geometry();
  // Appendix B: P(cell) = 1/4 sum over the (up to) four overlapping views / sum of all E.
  double all = 0;
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m)
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) all += lf.E(m, n, k, j).r;
  EXPECT_EQ(s.intervalsU(), g.Nu + 1);
  EXPECT_EQ(s.intervalsV(), g.Nv + 1);
  double sum = 0;
  for (int I = 0; I < s.intervalsU(); ++I)
    for (int J = 0; J < s.intervalsV(); ++J)
      for (int K = 0; K < g.globalWidth(); ++K)
        for (int L = 0; L < g.globalHeight(); ++L) {
          double quarter = 0;
          for (int m = I - 1; m <= I; ++m)
            for (int n = J - 1; n <= J; ++n) {
              const int k = K - g.offsetS(std::max(0, m)), j = L - g.offsetT(std::max(0, n));
              if (m < 0 || n < 0 || m >= g.Nu || n >= g.Nv || k < 0 || j < 0 || k >= g.W ||
                  j >= g.H)
                continue;
              quarter += 0.25 * lf.E(m, n, k, j).r;
            }
          const double p = s.cellProbability(I, J, K, L);
          ASSERT_NEAR(p, quarter / all, 1e-12) << I << " " << J << " " << K << " " << L;
          sum += p;
        }
  EXPECT_NEAR(sum, 1, 1e-12);
  EXPECT_NEAR(s.proposalFlux(), lf.totalFlux()[0], 1e-9 * lf.totalFlux()[0]);
}

TEST(EmissionSampler, ExactCellSamplingHasZeroVariance) {
  for (Kind kind : {Kind::Beam, Kind::RandomGrey})
    for (const char* basis : {"bellq", "hat", "box"})
      for (Lookup lookup : {Lookup::Binary, Lookup::Inverted, Lookup::Alias})
        for (TableLayout layout : {TableLayout::Views, TableLayout::Cells}) {
          const LightField lf = testLightField(kind, basis);
          const EmissionSampler s(lf, {lookup, CellSampling::Exact, layout});
          const double flux = lf.totalFlux()[1];
          Rng rng(21);
          for (int i = 0; i < 20000; ++i) {
            const EmissionSample e = s.sample(uniform4(rng));
            for (size_t c = 0; c < 3; ++c)
              ASSERT_NEAR(e.power[c], flux, 1e-9 * flux) << basis << " " << toString(lookup);
          }
        }
}

// The non-negative field of a measurement with negative coefficients: no clamp, no scale, and
// every photon carries the same power summed over the channels (the proposal is that sum); the
// mean per channel is the Eq. 10 flux.
TEST(EmissionSampler, TheNonNegativeFieldOfANegativeMeasurementHasEqualPowerPhotons) {
  for (const char* basis : {"bellq", "hat"})
    for (TableLayout layout : {TableLayout::Views, TableLayout::Cells})
      for (StorageKind storage : {StorageKind::Float32, StorageKind::Half}) {
        const LightField measured = testLightField(Kind::Negative, basis, 1, 1, storage);
        const LightField lf = testLightField(Kind::NonNegative, basis, 1, 1, storage);
        const EmissionSampler s(lf, {Lookup::Alias, CellSampling::Exact, layout});
        EXPECT_EQ(s.fluxScale(), (Color{1, 1, 1}));
        const Color eq10 = measured.totalFlux();
        const double total = eq10[0] + eq10[1] + eq10[2];
        Rng rng(23);
        constexpr int kN = 200000;
        Color sum{0, 0, 0}, sq{0, 0, 0};
        for (int i = 0; i < kN; ++i) {
          const EmissionSample e = s.sample(uniform4(rng));
          ASSERT_NEAR(e.power[0] + e.power[1] + e.power[2], total, 1e-6 * total) << basis;
          for (size_t c = 0; c < 3; ++c) {
            sum[c] += e.power[c];
            sq[c] += e.power[c] * e.power[c];
          }
        }
        for (size_t c = 0; c < 3; ++c) {
          const double mean = sum[c] / kN,
                       sigma = std::sqrt(std::max(0.0, sq[c] / kN - mean * mean) / kN);
          EXPECT_NEAR(mean, eq10[c], 4 * sigma + 2e-3 * eq10[c]) << basis << " channel " << c;
        }
      }
}

// A batch gives exactly the photons one call each would, for every layout and sampler,
// in batches of any size (the views layout works in groups of 32).
TEST(EmissionSampler, ABatchIsThePhotonsOneAfterAnother) {
  for (Kind kind : {Kind::Beam, Kind::Negative})
    for (const SamplerOptions o :
         {SamplerOptions{Lookup::Alias, CellSampling::Exact, TableLayout::Views},
          SamplerOptions{Lookup::Binary, CellSampling::Exact, TableLayout::Views},
          SamplerOptions{Lookup::Alias, CellSampling::Exact, TableLayout::Cells},
          SamplerOptions{Lookup::Inverted, CellSampling::Uniform, TableLayout::Cells}}) {
      const LightField lf = testLightField(kind, "bellq", -2, 1);
      const EmissionSampler s(lf, o);
      Rng rng(5);
      std::vector<Uniform4> u(1000);
      for (Uniform4& x : u) x = uniform4(rng);
      for (size_t size : {size_t{1}, size_t{31}, size_t{32}, size_t{33}, size_t{1000}}) {
        std::vector<EmissionSample> out(size);
        s.sample(std::span<const Uniform4>(u.data(), size), out);
        for (size_t i = 0; i < size; ++i) {
          const EmissionSample one = s.sample(u[i]);
          ASSERT_EQ(one.ray.u, out[i].ray.u) << i;
          ASSERT_EQ(one.ray.v, out[i].ray.v) << i;
          ASSERT_EQ(one.ray.s, out[i].ray.s) << i;
          ASSERT_EQ(one.ray.t, out[i].ray.t) << i;
          ASSERT_EQ(one.pdf4, out[i].pdf4) << i;
          for (size_t c = 0; c < 3; ++c) ASSERT_EQ(one.power[c], out[i].power[c]) << i;
        }
      }
    }
}

// The views layout and the cell table hold the same exact distribution: the same pdf for any ray.
TEST(EmissionSampler, ViewsAndCellsLayoutsHaveTheSamePdf) {
  for (Kind kind : {Kind::Beam, Kind::RandomGrey, Kind::Negative})
    for (int sw : {1, -2, 0}) {
      const LightField lf = testLightField(kind, "bellq", sw, 1);
      const EmissionSampler views(lf, {Lookup::Alias, CellSampling::Exact, TableLayout::Views});
      const EmissionSampler cells(lf, {Lookup::Alias, CellSampling::Exact, TableLayout::Cells});
      EXPECT_NEAR(views.proposalFlux(), cells.proposalFlux(), 1e-6 * cells.proposalFlux());
      EXPECT_EQ(views.cellCount(), cells.cellCount());
      // Smaller than the cell table; no copy of the proposal.
      EXPECT_LT(views.memoryBytes(), cells.memoryBytes() / 2);
      Rng rng(3);
      for (int i = 0; i < 3000; ++i) {
        const EmissionSample e = cells.sample(uniform4(rng));
        ASSERT_NEAR(views.pdf4(e.ray), e.pdf4, 1e-6 * e.pdf4);
        const EmissionSample f = views.sample(uniform4(rng));
        ASSERT_NEAR(cells.pdf4(f.ray), f.pdf4, 1e-6 * f.pdf4);
        ASSERT_NEAR(views.positionPdf(f.ray.u, f.ray.v), cells.positionPdf(f.ray.u, f.ray.v),
                    1e-6 * cells.positionPdf(f.ray.u, f.ray.v));
      }
    }
}

// Compact coefficients: the photons carry the Eq. 10 flux of what is stored, which is
// within the storage's bound of the float32 flux.
TEST(EmissionSampler, CompactStorageKeepsTheFluxAndTheZeroVariance) {
  const LightField exact = testLightField(Kind::Beam);
  for (StorageKind k : {StorageKind::Half, StorageKind::SignedRgbe}) {
    const LightField lf = testLightField(Kind::Beam, "bellq", 1, 1, k);
    EXPECT_NEAR(lf.totalFlux()[1], exact.totalFlux()[1],
                storageErrorBound(k) * exact.totalFlux()[1])
        << toString(k);
    const EmissionSampler s(lf);
    Rng rng(9);
    const double flux = lf.totalFlux()[1];
    for (int i = 0; i < 5000; ++i) {
      const EmissionSample e = s.sample(uniform4(rng));
      // A grey light field stays grey in either form: every photon carries the flux.
      ASSERT_NEAR(e.power[1], flux, 1e-9 * flux) << toString(k);
    }
  }
}

TEST(EmissionSampler, MeanPowerIsTheEquation10FluxForBothCellSamplers) {
  for (CellSampling cell : {CellSampling::Uniform, CellSampling::Exact})
    for (Lookup lookup : {Lookup::Inverted, Lookup::Alias}) {
      const LightField lf = testLightField(Kind::Beam);
      const EmissionSampler s(lf, {lookup, cell});
      Rng rng(4);
      const int n = 200000;
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += s.sample(uniform4(rng)).power[0] / n;
      EXPECT_NEAR(sum, lf.totalFlux()[0], 0.005 * lf.totalFlux()[0])
          << toString(cell) << " " << toString(lookup);
    }
}

TEST(EmissionSampler, PdfOfASampledRayIsThePdfItWasSampledWith) {
  for (Kind kind : {Kind::Beam, Kind::Negative})
    for (CellSampling cell : {CellSampling::Uniform, CellSampling::Exact})
      for (int sw : {1, -2, 0}) {
        const LightField lf = testLightField(kind, "bellq", sw, 1);
        const EmissionSampler s(lf, {Lookup::Alias, cell});
        Rng rng(8);
        for (int i = 0; i < 5000; ++i) {
          const EmissionSample e = s.sample(uniform4(rng));
          ASSERT_GT(e.pdf4, 0);
          ASSERT_NEAR(s.pdf4(e.ray), e.pdf4, 1e-9 * e.pdf4);
          ASSERT_NEAR(s.pdf(e.origin, e.direction), e.pdf, 1e-6 * e.pdf);
          ASSERT_NEAR(length(e.direction), 1, 1e-12);
        }
        // No density outside the table.
        EXPECT_EQ(s.pdf4({1, 1, 1, 1}), 0);
      }
}

TEST(EmissionSampler, UniformCellSamplingInverts) {
  const LightField lf = testLightField(Kind::Beam);
  for (Lookup lookup : {Lookup::Binary, Lookup::Inverted}) {
    const EmissionSampler s(lf, {lookup, CellSampling::Uniform});
    Rng rng(10);
    for (int i = 0; i < 5000; ++i) {
      const std::array<double, 4> u = uniform4(rng);
      const std::optional<std::array<double, 4>> back = s.invert(s.sample(u).ray);
      ASSERT_TRUE(back);
      for (size_t k = 0; k < 4; ++k) ASSERT_NEAR((*back)[k], u[k], 1e-9);
    }
  }
  const EmissionSampler alias(lf, {Lookup::Alias, CellSampling::Uniform});
  EXPECT_THROW((void)alias.invert({0, 0, 0, 0}), Error);
}

TEST(EmissionSampler, NegativeCoefficientsAreWeightedByTheClampedReconstruction) {
  const LightField lf = testLightField(Kind::Negative);
  const EmissionSampler s(lf, {Lookup::Alias, CellSampling::Exact});
  Rng rng(12);
  // The power is max(0, reconstruction) / proposal density: compare with the light field's own
  // clamped radiance along the ray (Eq. 8) times the geometric term.
  const LightFieldGeometry& g = lf.geometry();
  double lo = 1e300, hi = 0;
  for (int i = 0; i < 5000; ++i) {
    const EmissionSample e = s.sample(uniform4(rng));
    const Color L = lf.radiance(e.ray);
    const Vec3 d(e.ray.s - e.ray.u, e.ray.t - e.ray.v, g.d);
    const double R2 = dot(d, d), geo = g.d * g.d / (R2 * R2);
    for (size_t c = 0; c < 3; ++c)
      ASSERT_NEAR(e.power[c], s.fluxScale()[c] * L[c] * geo / e.pdf4,
                  1e-6 * (std::abs(e.power[c]) + 1e-12));
    lo = std::min(lo, e.power[0]);
    hi = std::max(hi, e.power[0]);
  }
  EXPECT_GT(hi, lo);  // powers spread once coefficients are negative
}

// Photons carry the measured (Eq. 10) flux, not the clamped reconstruction's (which is larger
// with negative coefficients): the mean photon power over independent random numbers matches
// Eq. 10 within its noise, and the clamped flux is where the scale comes from.
TEST(EmissionSampler, PhotonsCarryTheEq10FluxWithNegativeCoefficients) {
  const LightField lf = testLightField(Kind::Negative);
  const auto eq10 = lf.totalFlux();
  for (const CellSampling cell : {CellSampling::Exact, CellSampling::Uniform}) {
    const EmissionSampler s(lf, {Lookup::Alias, cell});
    EXPECT_GT(s.clampedFlux()[0], 1.01 * eq10[0]);  // the clamp adds light here
    Rng rng(99);
    constexpr int kN = 400000;
    double sum = 0, sq = 0;
    for (int i = 0; i < kN; ++i) {
      const double p = s.sample(uniform4(rng)).power[0];
      sum += p;
      sq += p * p;
    }
    const double mean = sum / kN, sigma = std::sqrt(std::max(0.0, sq / kN - mean * mean) / kN);
    EXPECT_NEAR(mean, eq10[0], 4 * sigma + 1e-4 * eq10[0]) << toString(cell);
    EXPECT_NEAR(s.clampedFlux()[0] * s.fluxScale()[0], eq10[0], 1e-9 * eq10[0]);
  }
  // Without negative coefficients nothing is scaled.
  const LightField plain = testLightField(Kind::Beam);
  const EmissionSampler p(plain);
  EXPECT_EQ(p.fluxScale()[0], 1.0);
}

// ---- chi-square tests on the position marginal and the direction distribution -------------

struct Histogram {
  int nx, ny;
  double x0, x1, y0, y1;
  std::vector<double> counts;
  Histogram(int nx_, int ny_, double a, double b, double c, double d)
      : nx(nx_), ny(ny_), x0(a), x1(b), y0(c), y1(d), counts(static_cast<size_t>(nx_) * ny_, 0) {}
  void add(double x, double y) {
    const double fx = (x - x0) / (x1 - x0) * nx, fy = (y - y0) / (y1 - y0) * ny;
    if (fx >= 0 && fx < nx && fy >= 0 && fy < ny)
      counts[static_cast<size_t>(fy) * nx + static_cast<size_t>(fx)] += 1;
  }
  double binLo(double a, double b, int n, int i) const { return a + (b - a) * i / n; }
};

// Position on S in grid units: exact sampling has marginal sum_mn (sum_kl E+) phi_m phi_n / W;
// uniform cell sampling is piecewise constant per interval pair.
std::vector<double> expectedPositions(const EmissionSampler& s, const Histogram& h, int samples) {
  const LightField& lf = s.lightField();
  const LightFieldGeometry& g = lf.geometry();
  const PiecewisePolynomial& phi = lf.basis().primal.function();
  std::vector<double> p(h.counts.size(), 0);
  auto overlap = [](double a0, double a1, double b0, double b1) {
    return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
  };
  if (s.options().cell == CellSampling::Exact) {
    std::vector<double> viewMass(g.viewCount(), 0);
    double total = 0;
    for (int n = 0; n < g.Nv; ++n)
      for (int m = 0; m < g.Nu; ++m)
        for (int j = 0; j < g.H; ++j)
          for (int k = 0; k < g.W; ++k) {
            const Color e = lf.E(m, n, k, j);
            const double ep = (std::max(0.0, e.r) + std::max(0.0, e.g) + std::max(0.0, e.b)) / 3.0;
            viewMass[static_cast<size_t>(n) * g.Nu + m] += ep;
            total += ep;
          }
    for (int by = 0; by < h.ny; ++by)
      for (int bx = 0; bx < h.nx; ++bx) {
        const double xa = h.binLo(h.x0, h.x1, h.nx, bx), xb = h.binLo(h.x0, h.x1, h.nx, bx + 1);
        const double ya = h.binLo(h.y0, h.y1, h.ny, by), yb = h.binLo(h.y0, h.y1, h.ny, by + 1);
        double sum = 0;
        for (int n = 0; n < g.Nv; ++n)
          for (int m = 0; m < g.Nu; ++m)
            sum += viewMass[static_cast<size_t>(n) * g.Nu + m] * phi.integral(xa - m, xb - m) *
                   phi.integral(ya - n, yb - n);
        p[static_cast<size_t>(by) * h.nx + bx] = samples * sum / total;
      }
  } else {
    for (int I = 0; I < s.intervalsU(); ++I)
      for (int J = 0; J < s.intervalsV(); ++J) {
        double pij = 0;
        for (int K = 0; K < g.globalWidth(); ++K)
          for (int L = 0; L < g.globalHeight(); ++L) pij += s.cellProbability(I, J, K, L);
        const double a = s.intervalStartU(I), c = s.intervalStartV(J);
        for (int by = 0; by < h.ny; ++by)
          for (int bx = 0; bx < h.nx; ++bx)
            p[static_cast<size_t>(by) * h.nx + bx] +=
                samples * pij *
                overlap(a, a + 1, h.binLo(h.x0, h.x1, h.nx, bx),
                        h.binLo(h.x0, h.x1, h.nx, bx + 1)) *
                overlap(c, c + 1, h.binLo(h.y0, h.y1, h.ny, by), h.binLo(h.y0, h.y1, h.ny, by + 1));
      }
  }
  return p;
}

// Direction as the slopes x = (s - u) / d, y = (t - v) / d, integrated per bin along each axis
// exactly (axisOverlap) and combined per view and pixel (exact) or per cell (uniform).
std::vector<double> expectedDirections(const EmissionSampler& s, const Histogram& h, int samples) {
  const LightField& lf = s.lightField();
  const LightFieldGeometry& g = lf.geometry();
  const PiecewisePolynomial& phi = lf.basis().primal.function();
  const bool exact = s.options().cell == CellSampling::Exact;
  const int GW = g.globalWidth(), GH = g.globalHeight();
  // X[a][K][bx]: a is a view m (exact) or an interval I (uniform).
  const int NA = exact ? g.Nu : s.intervalsU(), NB = exact ? g.Nv : s.intervalsV();
  auto table = [&](int count, int pixels, int bins, double lo, double hi, double origin,
                   double step, double p0, double dp, double first, bool isU) {
    std::vector<double> X(static_cast<size_t>(count) * pixels * bins, 0);
    for (int a = 0; a < count; ++a)
      for (int K = 0; K < pixels; ++K)
        for (int b = 0; b < bins; ++b) {
          const double xa = lo + (hi - lo) * b / bins, xb = lo + (hi - lo) * (b + 1) / bins;
          double v;
          if (exact) {
            std::vector<double> breaks;
            for (double br : phi.breaks()) breaks.push_back(br + a);
            v = testing::axisOverlap([&](double gu) { return phi(gu - a); }, breaks,
                                     a + phi.support().first, a + phi.support().second, origin,
                                     step, g.d, p0 + K * dp, p0 + (K + 1) * dp, xa, xb);
          } else {
            const double start = isU ? s.intervalStartU(a) : s.intervalStartV(a);
            (void)first;
            v = testing::axisOverlap([](double) { return 1.0; }, {}, start, start + 1, origin, step,
                                     g.d, p0 + K * dp, p0 + (K + 1) * dp, xa, xb);
          }
          X[(static_cast<size_t>(a) * pixels + K) * bins + b] = v;
        }
    return X;
  };
  const std::vector<double> X =
      table(NA, GW, h.nx, h.x0, h.x1, g.uView(0), g.du, g.s0(), g.ds, 0, true);
  const std::vector<double> Y =
      table(NB, GH, h.ny, h.y0, h.y1, g.vView(0), g.dv, g.t0(), g.dt, 0, false);
  std::vector<double> p(h.counts.size(), 0);
  auto accumulate = [&](int a, int b, int K, int L, double w) {
    if (w == 0) return;
    for (int by = 0; by < h.ny; ++by) {
      const double y = Y[(static_cast<size_t>(b) * GH + L) * h.ny + by];
      if (y == 0) continue;
      for (int bx = 0; bx < h.nx; ++bx)
        p[static_cast<size_t>(by) * h.nx + bx] +=
            w * y * X[(static_cast<size_t>(a) * GW + K) * h.nx + bx];
    }
  };
  if (exact) {
    double total = 0;
    for (int n = 0; n < g.Nv; ++n)
      for (int m = 0; m < g.Nu; ++m)
        for (int j = 0; j < g.H; ++j)
          for (int k = 0; k < g.W; ++k) {
            const Color e = lf.E(m, n, k, j);
            const double ep = (std::max(0.0, e.r) + std::max(0.0, e.g) + std::max(0.0, e.b)) / 3.0;
            total += ep;
            accumulate(m, n, k + g.offsetS(m), j + g.offsetT(n), ep);
          }
    for (double& v : p) v *= samples / total;
  } else {
    for (int I = 0; I < s.intervalsU(); ++I)
      for (int J = 0; J < s.intervalsV(); ++J)
        for (int K = 0; K < GW; ++K)
          for (int L = 0; L < GH; ++L)
            accumulate(I, J, K, L, samples * s.cellProbability(I, J, K, L));
  }
  return p;
}

struct ChiCase {
  Kind kind;
  CellSampling cell;
  Lookup lookup;
  TableLayout layout = TableLayout::Views;
  StorageKind storage = StorageKind::Float32;
  const char* basis = "bellq";
};

class EmissionChiSquare : public ::testing::TestWithParam<ChiCase> {};

TEST_P(EmissionChiSquare, PositionOnSAndDirection) {
  const ChiCase c = GetParam();
  const LightField lf = testLightField(c.kind, c.basis, 1, 1, c.storage);
  const EmissionSampler s(lf, {c.lookup, c.cell, c.layout});
  const LightFieldGeometry& g = lf.geometry();
  // Bins deliberately not aligned with the cells.
  Histogram pos(23, 17, s.intervalStartU(0), s.intervalStartU(s.intervalsU()), s.intervalStartV(0),
                s.intervalStartV(s.intervalsV()));
  const double uLo = g.uView(0) + s.intervalStartU(0) * g.du,
               uHi = g.uView(0) + s.intervalStartU(s.intervalsU()) * g.du;
  const double vLo = g.vView(0) + s.intervalStartV(0) * g.dv,
               vHi = g.vView(0) + s.intervalStartV(s.intervalsV()) * g.dv;
  Histogram dir(19, 21, (g.s0() - uHi) / g.d, (g.s0() + g.globalWidth() * g.ds - uLo) / g.d,
                (g.t0() - vHi) / g.d, (g.t0() + g.globalHeight() * g.dt - vLo) / g.d);
  const int n = 300000;
  Rng rng(31);
  for (int i = 0; i < n; ++i) {
    const EmissionSample e = s.sample(uniform4(rng));
    pos.add((e.ray.u - g.uView(0)) / g.du, (e.ray.v - g.vView(0)) / g.dv);
    dir.add((e.ray.s - e.ray.u) / g.d, (e.ray.t - e.ray.v) / g.d);
  }
  const ChiSquareResult rp = chiSquareTest(pos.counts, expectedPositions(s, pos, n));
  const ChiSquareResult rd = chiSquareTest(dir.counts, expectedDirections(s, dir, n));
  EXPECT_GT(rp.pValue, kLevel) << "position: " << rp.summary();
  EXPECT_GT(rd.pValue, kLevel) << "direction: " << rd.summary();
  EXPECT_GT(rp.degreesOfFreedom, 100);
  EXPECT_GT(rd.degreesOfFreedom, 100);
}

INSTANTIATE_TEST_SUITE_P(
    LightFields, EmissionChiSquare,
    ::testing::Values(
        ChiCase{Kind::Beam, CellSampling::Exact, Lookup::Alias},
        ChiCase{Kind::Beam, CellSampling::Uniform, Lookup::Inverted},
        ChiCase{Kind::RandomGrey, CellSampling::Exact, Lookup::Inverted},
        ChiCase{Kind::RandomGrey, CellSampling::Uniform, Lookup::Binary},
        ChiCase{Kind::Negative, CellSampling::Exact, Lookup::Alias},
        ChiCase{Kind::Negative, CellSampling::Uniform, Lookup::Alias},
        ChiCase{Kind::NonNegative, CellSampling::Exact, Lookup::Alias},
        ChiCase{Kind::NonNegative, CellSampling::Exact, Lookup::Inverted, TableLayout::Cells},
        ChiCase{Kind::NonNegative, CellSampling::Exact, Lookup::Alias, TableLayout::Views,
                StorageKind::Half},
        // The paper's cell table for exact sampling (the views layout above).
        ChiCase{Kind::Beam, CellSampling::Exact, Lookup::Alias, TableLayout::Cells},
        ChiCase{Kind::Negative, CellSampling::Exact, Lookup::Inverted, TableLayout::Cells},
        // Compact coefficients.
        ChiCase{Kind::Negative, CellSampling::Exact, Lookup::Alias, TableLayout::Views,
                StorageKind::Half},
        ChiCase{Kind::Beam, CellSampling::Exact, Lookup::Alias, TableLayout::Views,
                StorageKind::SignedRgbe},
        // The other bases (phi's pieces on their own uniform grids).
        ChiCase{Kind::RandomGrey, CellSampling::Exact, Lookup::Alias, TableLayout::Views,
                StorageKind::Float32, "hat"},
        ChiCase{Kind::Beam, CellSampling::Exact, Lookup::Binary, TableLayout::Views,
                StorageKind::Float32, "box"}));

TEST(EmissionChiSquareFails, WhenTheWrongCellSamplerIsTested) {
  // The exact sampler's samples against the uniform sampler's expectation: the test must see it.
  const LightField lf = testLightField(Kind::Beam);
  const EmissionSampler exact(lf, {Lookup::Alias, CellSampling::Exact}),
      uniform(lf, {Lookup::Alias, CellSampling::Uniform});
  const LightFieldGeometry& g = lf.geometry();
  Histogram pos(23, 17, exact.intervalStartU(0), exact.intervalStartU(exact.intervalsU()),
                exact.intervalStartV(0), exact.intervalStartV(exact.intervalsV()));
  const int n = 300000;
  Rng rng(2);
  for (int i = 0; i < n; ++i) {
    const EmissionSample e = exact.sample(uniform4(rng));
    pos.add((e.ray.u - g.uView(0)) / g.du, (e.ray.v - g.vView(0)) / g.dv);
  }
  EXPECT_LT(chiSquareTest(pos.counts, expectedPositions(uniform, pos, n)).pValue, 1e-6);
}

TEST(EmissionSampler, PositionSamplingFollowsTheMarginalOfTheEmission) {
  for (Kind kind : {Kind::Beam, Kind::Negative}) {
    const LightField lf = testLightField(kind);
    const EmissionSampler s(lf, {Lookup::Alias, CellSampling::Exact});
    const LightFieldGeometry& g = lf.geometry();
    Histogram pos(23, 17, s.intervalStartU(0), s.intervalStartU(s.intervalsU()),
                  s.intervalStartV(0), s.intervalStartV(s.intervalsV()));
    const int n = 300000;
    Rng rng(41);
    for (int i = 0; i < n; ++i) {
      const auto p = s.samplePosition({rng.uniform(), rng.uniform(), rng.uniform()});
      ASSERT_GT(p.pdfArea, 0);
      ASSERT_NEAR(s.positionPdf(p.u, p.v), p.pdfArea, 1e-12 * p.pdfArea);
      pos.add((p.u - g.uView(0)) / g.du, (p.v - g.vView(0)) / g.dv);
    }
    const ChiSquareResult r = chiSquareTest(pos.counts, expectedPositions(s, pos, n));
    EXPECT_GT(r.pValue, kLevel) << r.summary();
    // The area pdf integrates to one over S (midpoint rule on a fine grid).
    double integral = 0;
    const double u0 = g.uView(0) + s.intervalStartU(0) * g.du,
                 v0 = g.vView(0) + s.intervalStartV(0) * g.dv;
    const int N = 400;
    const double hu = s.intervalsU() * g.du / N, hv = s.intervalsV() * g.dv / N;
    for (int a = 0; a < N; ++a)
      for (int b = 0; b < N; ++b)
        integral += s.positionPdf(u0 + (a + 0.5) * hu, v0 + (b + 0.5) * hv) * hu * hv;
    EXPECT_NEAR(integral, 1, 1e-3);
  }
}

TEST(EmissionSampler, PositionSamplingTowardsAPointIsADensityWithItsPdf) {
  const LightField lf = testLightField(Kind::Beam);
  const EmissionSampler s(lf);
  const LightFieldGeometry& g = lf.geometry();
  Rng rng(44);
  for (const Vec3 x : {Vec3(0, 0, 0.2), Vec3(0.01, -0.005, 0.08), Vec3(-0.02, 0.01, 0.5)}) {
    Histogram pos(23, 17, s.intervalStartU(0), s.intervalStartU(s.intervalsU()),
                  s.intervalStartV(0), s.intervalStartV(s.intervalsV()));
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const auto p = s.samplePositionTowards(x, {rng.uniform(), rng.uniform(), rng.uniform()});
      ASSERT_GT(p.pdfArea, 0);
      ASSERT_NEAR(s.positionPdfTowards(x, p.u, p.v), p.pdfArea, 1e-9 * p.pdfArea);
      pos.add((p.u - g.uView(0)) / g.du, (p.v - g.vView(0)) / g.dv);
    }
    // Expected counts: the pdf integrated per bin (midpoint rule, 8 x 8 per bin).
    std::vector<double> expected(pos.counts.size(), 0);
    const double bu = (pos.x1 - pos.x0) / pos.nx, bv = (pos.y1 - pos.y0) / pos.ny;
    for (int by = 0; by < pos.ny; ++by)
      for (int bx = 0; bx < pos.nx; ++bx)
        for (int a = 0; a < 8; ++a)
          for (int b = 0; b < 8; ++b) {
            const double gu = pos.x0 + (bx + (a + 0.5) / 8) * bu,
                         gv = pos.y0 + (by + (b + 0.5) / 8) * bv;
            expected[static_cast<size_t>(by) * pos.nx + bx] +=
                n * s.positionPdfTowards(x, g.uView(0) + gu * g.du, g.vView(0) + gv * g.dv) *
                (bu * g.du / 8) * (bv * g.dv / 8);
          }
    double total = 0;
    for (double e : expected) total += e;
    EXPECT_NEAR(total, n, 0.01 * n);
    // The midpoint rule is not exact at the basis knots: a loose goodness-of-fit check.
    const ChiSquareResult r = chiSquareTest(pos.counts, expected);
    EXPECT_GT(r.pValue, 1e-6) << r.summary();
  }
}

// ---- photons onto a plane reproduce the projection ----------------------------------------

TEST(EmissionSampler, SplattedPhotonsReproduceTheProjection) {
  const LightField lf = testLightField(Kind::Beam);
  const EmissionSampler s(lf, {Lookup::Alias, CellSampling::Exact});
  ProjectionSpec spec;
  spec.distance = 0.08;
  spec.width = spec.height = 0.05;
  spec.resX = spec.resY = 20;
  const Image truth = project(lf, spec);
  const int n = 400000;
  std::vector<double> E(static_cast<size_t>(spec.resX) * spec.resY, 0);
  const double pixelArea = spec.width / spec.resX * spec.height / spec.resY;
  Rng rng(17);
  for (int i = 0; i < n; ++i) {
    const EmissionSample e = s.sample(uniform4(rng));
    const double t = (spec.distance - e.origin.z) / e.direction.z;
    const double x = e.origin.x + t * e.direction.x, y = e.origin.y + t * e.direction.y;
    const double fx = (x - (spec.centre.x - spec.width / 2)) / spec.width * spec.resX;
    const double fy =
        ((spec.centre.y + spec.height / 2) - y) / spec.height * spec.resY;  // row 0 at the top
    if (fx >= 0 && fx < spec.resX && fy >= 0 && fy < spec.resY)
      E[static_cast<size_t>(fy) * spec.resX + static_cast<size_t>(fx)] +=
          e.power[0] / n / pixelArea;
  }
  double num = 0, den = 0, flux = 0;
  for (int r = 0; r < spec.resY; ++r)
    for (int c = 0; c < spec.resX; ++c) {
      const double a = E[static_cast<size_t>(r) * spec.resX + c], b = truth.at(c, r, 0);
      num += (a - b) * (a - b);
      den += b * b;
      flux += b * pixelArea;
    }
  // Equal-power photons: the expected squared error per pixel is E * power / (n area).
  const double noise = std::sqrt(flux * lf.totalFlux()[0] / n / (pixelArea * pixelArea) / den);
  EXPECT_LT(std::sqrt(num / den), 1.5 * noise) << "noise " << noise;
  EXPECT_GT(flux, 0.5 * lf.totalFlux()[0]);
}

// The photons a renderer gets (splatPhotons: the sampler's own photons binned, not the projection's
// code) are the light field's projection within their noise, also for a measurement with negative
// coefficients once it is read as its non-negative field; read clamped (the paper), they are not.
TEST(EmissionSampler, PhotonsOfTheNonNegativeFieldAreItsProjection) {
  for (const char* basis : {"bellq", "hat"}) {
    const LightField measured = testLightField(Kind::Negative, basis);
    const LightField lf = makeNonNegative(measured);
    ProjectionSpec spec;
    spec.distance = 0.07;
    spec.width = spec.height = 0.06;
    spec.resX = spec.resY = 16;
    const EmissionSampler s(lf);
    const PhotonProjection photons = splatPhotons(s, spec, 1000000, 3);
    const double error = relativeRmseY(photons.irradiance, project(lf, spec));
    EXPECT_LT(error, 1.5 * photons.relativeNoise) << basis;
    EXPECT_GT(photons.relativeNoise, 0);
    const Color eq10 = measured.totalFlux();
    EXPECT_NEAR(photons.flux.luminance(), eq10.luminance(), 2e-3 * eq10.luminance()) << basis;
    // The paper's clamp: its photons are further from the projection of the same measurement.
    const EmissionSampler clamped(measured);
    const PhotonProjection c = splatPhotons(clamped, spec, 1000000, 3);
    EXPECT_GT(relativeRmseY(c.irradiance, project(measured, spec)), 3 * c.relativeNoise) << basis;
  }
}

// ---- the table on disk ---------------------------------------------------------------------

TEST(EmissionSampler, SavedTableIsLoadedAndAStaleOneRebuilt) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "luxfield_sampler_test";
  std::filesystem::create_directories(dir);
  const std::filesystem::path table = dir / "lf.sampler";
  std::filesystem::remove(table);
  const LightField lf = testLightField(Kind::Beam);
  std::string status;
  const EmissionSampler built =
      EmissionSampler::open(lf, table, {Lookup::Alias, CellSampling::Exact}, &status);
  EXPECT_NE(status.find("built"), std::string::npos) << status;
  ASSERT_TRUE(std::filesystem::exists(table));
  const EmissionSampler loaded =
      EmissionSampler::open(lf, table, {Lookup::Alias, CellSampling::Exact}, &status);
  EXPECT_NE(status.find("loaded"), std::string::npos) << status;
  Rng a(1), b(1);
  for (int i = 0; i < 1000; ++i) {
    const EmissionSample x = built.sample(uniform4(a)), y = loaded.sample(uniform4(b));
    ASSERT_EQ(x.ray.u, y.ray.u);
    ASSERT_EQ(x.ray.t, y.ray.t);
    ASSERT_EQ(x.power[0], y.power[0]);
  }
  // Other data: the key differs, the table is rebuilt.
  const LightField other = testLightField(Kind::RandomGrey);
  EXPECT_NE(EmissionSampler::dataKey(lf), EmissionSampler::dataKey(other));
  bool stale = false;
  EXPECT_FALSE(EmissionSampler::load(other, table, {Lookup::Alias, CellSampling::Exact}, &stale));
  EXPECT_TRUE(stale);
  (void)EmissionSampler::open(other, table, {Lookup::Alias, CellSampling::Exact}, &status);
  EXPECT_NE(status.find("stale"), std::string::npos) << status;
  // A damaged file is an error naming it.
  {
    std::ofstream out(table, std::ios::binary | std::ios::trunc);
    out << "LXFSAMP1garbage";
  }
  try {
    (void)EmissionSampler::load(other, table, {Lookup::Alias, CellSampling::Exact});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lf.sampler"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// A table whose header and key are intact but whose contents are damaged was
// used as it was (segfaults, NaN or zero-direction photons). Each damage is refused by load()
// naming the file and what is wrong, and open() rebuilds the table, whose photons are then right.
// The stored arrays, in order: [0] the proposal, then per level (cumulative, alias entries, guide)
// at [1 + 3 level ...]; which array each damage goes to, per layout (the views layout has no
// proposal, no cumulative table with the alias lookup and only two levels), and the byte of the
// flipped bit.
struct DamageSites {
  TableLayout layout;
  size_t alias, cumulative, count, flip, flipOffset;
  bool hasCumulative;
};

class DamagedTable : public ::testing::TestWithParam<DamageSites> {};

TEST_P(DamagedTable, IsRefusedAndRebuilt) {
  const DamageSites site = GetParam();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("luxfield_sampler_damage_test_" + toString(site.layout));
  std::filesystem::create_directories(dir);
  const std::filesystem::path table = dir / "lf.sampler";
  const LightField lf = testLightField(Kind::Beam);
  const SamplerOptions o{Lookup::Alias, CellSampling::Exact, site.layout};
  std::filesystem::remove(table);
  const EmissionSampler reference = EmissionSampler::open(lf, table, o);
  std::string pristine;
  {
    std::ifstream in(table, std::ios::binary);
    pristine.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Offsets of the stored arrays: the 36-byte header, then (count, entries) for the proposal and
  // per level the cumulative table (8 bytes), the alias entries (8: probability, index) and the
  // guide table (4).
  std::vector<size_t> begin;
  size_t at = 36;
  const size_t sizes[13] = {4, 8, 8, 4, 8, 8, 4, 8, 8, 4, 8, 8, 4};
  for (size_t a = 0; a < 13; ++a) {
    uint64_t n = 0;
    std::memcpy(&n, pristine.data() + at, 8);
    begin.push_back(at + 8);
    at += 8 + n * sizes[a];
  }
  ASSERT_EQ(at + 8, pristine.size());  // then the checksum
  auto damaged = [&](const std::string& what, auto&& edit, const std::string& expected) {
    SCOPED_TRACE(what);
    std::string bytes = pristine;
    edit(bytes);
    {
      std::ofstream out(table, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    try {
      (void)EmissionSampler::load(lf, table, o);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("lf.sampler"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    std::string status;
    const EmissionSampler rebuilt = EmissionSampler::open(lf, table, o, &status);
    EXPECT_NE(status.find("damaged table replaced"), std::string::npos) << status;
    Rng a(3), b(3);
    for (int i = 0; i < 200; ++i) {
      const EmissionSample x = reference.sample(uniform4(a)), y = rebuilt.sample(uniform4(b));
      ASSERT_EQ(x.direction.z, y.direction.z);
      ASSERT_EQ(x.power[0], y.power[0]);
    }
    EXPECT_NO_THROW((void)EmissionSampler::load(lf, table, o));  // the rebuilt table was saved
  };
  auto put = [](std::string& bytes, size_t offset, auto value) {
    std::memcpy(bytes.data() + offset, &value, sizeof value);
  };
  const uint32_t huge = 0xfffffff0u;
  damaged(
      "alias index out of range", [&](std::string& b) { put(b, begin[site.alias] + 4, huge); },
      "alias index");
  if (site.hasCumulative)
    damaged(
        "NaN in a cumulative entry",
        [&](std::string& b) { put(b, begin[site.cumulative] + 8, std::nan("")); },
        "cumulative entry");
  if (site.layout == TableLayout::Cells)
    damaged(
        "NaN in the proposal", [&](std::string& b) { put(b, begin[0] + 4, std::nanf("")); },
        "proposal entry");
  damaged(
      "alias probability > 1", [&](std::string& b) { put(b, begin[site.alias] + 8, 7.0f); },
      "alias probability");
  damaged(
      "count changed", [&](std::string& b) { put(b, begin[site.count] - 8, uint64_t{1} << 60); },
      "entries");
  damaged(
      "a flipped low bit", [&](std::string& b) { b[begin[site.flip] + site.flipOffset] ^= 1; },
      "checksum");
  damaged(
      "trailing bytes", [&](std::string& b) { b += "xyz"; }, "trailing bytes");
  damaged(
      "truncated", [&](std::string& b) { b.resize(b.size() - 100); }, "truncated");
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Layouts, DamagedTable,
                         ::testing::Values(DamageSites{TableLayout::Cells, 11, 10, 4, 0, 20, true},
                                           // the flipped bit in an alias index (one in a
                                           // probability of 1 could make it exceed 1)
                                           DamageSites{TableLayout::Views, 5, 0, 5, 5, 36, false}),
                         [](const auto& p) { return toString(p.param.layout); });

}  // namespace
}  // namespace luxfield
