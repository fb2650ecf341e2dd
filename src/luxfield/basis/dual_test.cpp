// The computed duals: biorthogonality, partition of unity, flux conservation of narrow beams,
// and exact reproduction of every function in the primal span (docs/METHOD.md, Eq. 4-8 in 1D and
// 2D).
#include "luxfield/basis/dual.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {
namespace {

// Composite Simpson, independent of the solver's piecewise integration. Every breakpoint here
// is a multiple of 1/4 and every call uses a step that divides it, so the integrands (piecewise
// polynomials of degree <= 4) are integrated to rounding error.
template <typename F>
double simpson(F&& f, double a = -4, double b = 4, int n = 1 << 17) {
  // Each node takes the mean of the one-sided limits, so a jump that falls on an even node
  // (every breakpoint, when they are multiples of h) is integrated exactly.
  auto g = [&](double x) { return 0.5 * (f(x - 1e-13) + f(x + 1e-13)); };
  const double h = (b - a) / n;
  double s = g(a) + g(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * g(a + i * h);
  return s * h / 3;
}

}  // namespace

TEST(Dual, BiorthogonalToEveryShiftForEveryBasis) {
  for (const std::string& name : basisNames()) {
    const BasisPair pair = makeBasisPair(name);
    EXPECT_LE(pair.dual.biorthogonalityError, 1e-9) << name;
    for (int k = -4; k <= 4; ++k) {
      const double v = simpson([&](double x) { return pair.dual.phiDual(x) * pair.primal(x - k); });
      EXPECT_NEAR(v, k == 0 ? 1.0 : 0.0, 1e-9) << name << " shift " << k;
    }
  }
}

TEST(Dual, BiorthogonalForEveryCriterion) {
  for (DualCriterion c :
       {DualCriterion::MinNorm, DualCriterion::Smooth, DualCriterion::Smoothest}) {
    DualSpec spec = makeBasis("bellq").defaultDualSpec();
    spec.criterion = c;
    const DualSolution d = solveDual(makeBasis("bellq"), spec);
    EXPECT_LE(biorthogonalityError(d.phiDual, makeBasis("bellq").function()), 1e-9) << toString(c);
    EXPECT_LE(partitionOfUnityError(d.phiDual), 1e-9) << toString(c);
  }
}

TEST(Dual, ShiftsSumToOneAndIntegrateToOne) {
  for (const std::string& name : basisNames()) {
    const BasisPair pair = makeBasisPair(name);
    EXPECT_LE(partitionOfUnityError(pair.dual.phiDual, 10007), 1e-9) << name;
    EXPECT_NEAR(pair.dual.phiDual.integral(), 1, 1e-12) << name;
  }
}

TEST(Dual, BellqDualHasThePapersShape) {
  // Fig. 4: twice the reconstruction width, peak about 1.4, negative lobes about -0.2.
  const BasisPair pair = makeBasisPair("bellq");
  EXPECT_EQ(pair.dual.phiDual.support(), (std::pair<double, double>{-2, 2}));
  EXPECT_EQ(pair.dualWidthInSteps(), 4);
  EXPECT_NEAR(pair.dual.phiDual.maxValue(), 1.4, 0.05);
  EXPECT_NEAR(pair.dual.phiDual.minValue(), -0.2, 0.05);
  EXPECT_NEAR(pair.dual.phiDual(0.3), pair.dual.phiDual(-0.3), 1e-12);  // symmetric
  // C1 everywhere, also where it meets zero at +-2.
  for (double k = -2; k <= 2; k += 0.25)
    EXPECT_NEAR(pair.dual.phiDual.derivative(k - 1e-9), pair.dual.phiDual.derivative(k + 1e-9),
                1e-6)
        << k;
  // The box is its own dual.
  const BasisPair box = makeBasisPair("box");
  for (double x = -0.6; x < 0.6; x += 0.01) EXPECT_NEAR(box.dual.phiDual(x), box.primal(x), 1e-12);
}

// A beam narrower than one grid step, crossing S at offset x0, measured through every shifted
// dual and summed: the flux must not depend on x0 (it does when the dual's shifts do not sum
// to one, which biorthogonality alone does not give).
double measuredFlux(const PiecewisePolynomial& dual, double x0, double width) {
  double flux = 0;
  for (int k = -5; k <= 5; ++k) flux += dual.integral(x0 - width / 2 - k, x0 + width / 2 - k);
  return flux / width;  // a beam of unit flux spread uniformly over `width`
}

TEST(Dual, NarrowBeamFluxIsConservedWhereverItFalls) {
  const BasisPair pair = makeBasisPair("bellq");
  DualSpec noPou = pair.dual.spec;
  noPou.partitionOfUnity = false;
  const DualSolution oscillating = solveDual(pair.primal, noPou);
  double worst = 0, worstWithout = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x0 = i / 1000.0;
    for (double width : {0.01, 0.1, 0.37}) {
      worst = std::max(worst, std::abs(measuredFlux(pair.dual.phiDual, x0, width) - 1));
      worstWithout =
          std::max(worstWithout, std::abs(measuredFlux(oscillating.phiDual, x0, width) - 1));
    }
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_GT(worstWithout, 0.02);  // the minimum-norm dual without the condition: several percent
  EXPECT_LE(biorthogonalityError(oscillating.phiDual, pair.primal.function()), 1e-9);
}

TEST(Dual, ProjectionThenReconstructionReproducesThePrimalSpan1D) {
  Rng rng(11);
  for (const std::string& name : basisNames()) {
    const BasisPair pair = makeBasisPair(name);
    constexpr int J = 20;
    std::vector<double> a(J);
    for (double& v : a) v = 2 * rng.uniform() - 1;  // signed coefficients
    auto f = [&](double x) {
      double s = 0;
      for (int j = 0; j < J; ++j) s += a[static_cast<size_t>(j)] * pair.primal(x - j);
      return s;
    };
    // Measurement: c_k = integral f(x) phiDual(x - k) dx.
    std::vector<double> c(J);
    for (int k = 0; k < J; ++k)
      c[static_cast<size_t>(k)] = simpson([&](double x) { return f(x) * pair.dual.phiDual(x - k); },
                                          k - 4.0, k + 4.0, 1 << 15);
    for (int k = 0; k < J; ++k)
      EXPECT_NEAR(c[static_cast<size_t>(k)], a[static_cast<size_t>(k)], 1e-9) << name;
    for (int i = 0; i <= 2000; ++i) {
      const double x = (J - 1) * i / 2000.0;
      double rec = 0;
      for (int k = 0; k < J; ++k) rec += c[static_cast<size_t>(k)] * pair.primal(x - k);
      ASSERT_NEAR(rec, f(x), 1e-9) << name << " at " << x;
    }
  }
}

TEST(Dual, ProjectionThenReconstructionReproducesThePrimalSpan2D) {
  // Tensor products (Eq. 2): phi_ij(u,v) = phi_i(u) phi_j(v), measured through phiDual_mn.
  const BasisPair pair = makeBasisPair("bellq");
  constexpr int J = 6;
  Rng rng(12);
  double a[J][J];
  for (auto& row : a)
    for (double& v : row) v = 2 * rng.uniform() - 1;
  // The 2D inner product of separable functions factors, so c_mn = sum_ij a_ij G_im G_jn with
  // G_im = integral phi_i phiDual_m (1D Simpson); biorthogonality makes G the identity.
  double G[J][J];
  for (int i = 0; i < J; ++i)
    for (int m = 0; m < J; ++m)
      G[i][m] = simpson([&](double x) { return pair.primal(x - i) * pair.dual.phiDual(x - m); },
                        -5.0, 11.0, 1 << 16);
  for (int m = 0; m < J; ++m)
    for (int n = 0; n < J; ++n) {
      double c = 0;
      for (int i = 0; i < J; ++i)
        for (int j = 0; j < J; ++j) c += a[i][j] * G[i][m] * G[j][n];
      ASSERT_NEAR(c, a[m][n], 1e-9);
    }
}

TEST(Dual, ImpossibleSpacesFailClearly) {
  const Basis1D bellq = makeBasis("bellq");
  DualSpec s = bellq.defaultDualSpec();
  s.halfWidth = 0.5;  // too narrow to be biorthogonal and sum to one
  s.degree = 0;
  s.continuity = -1;
  EXPECT_THROW(solveDual(bellq, s), Error);
  s = bellq.defaultDualSpec();
  s.continuity = 2;  // C2 with quadratics
  EXPECT_THROW(solveDual(bellq, s), Error);
  s = bellq.defaultDualSpec();
  s.halfWidth = 2.1;  // not on the knot grid
  EXPECT_THROW(solveDual(bellq, s), Error);
  s = bellq.defaultDualSpec();
  s.knotsPerUnit = 0;
  EXPECT_THROW(solveDual(bellq, s), Error);
  EXPECT_THROW(parseDualCriterion("prettiest"), Error);
}

}  // namespace luxfield
