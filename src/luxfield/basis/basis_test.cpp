// The registered bases: Eq. 9, integral 1, partition of unity, the piecewise representation.
#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/basis/basis.h"
#include "luxfield/basis/bellq.h"
#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {

// Composite Simpson over [a, b] with n (even) intervals: independent of the bases' breakpoints.
template <typename F>
double simpson(F&& f, double a, double b, int n) {
  // Each node takes the mean of the one-sided limits, so a jump that falls on an even node
  // (every breakpoint, when they are multiples of h) is integrated exactly.
  auto g = [&](double x) { return 0.5 * (f(x - 1e-13) + f(x + 1e-13)); };
  const double h = (b - a) / n;
  double s = g(a) + g(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * g(a + i * h);
  return s * h / 3;
}

TEST(Bellq, MatchesEquation9Everywhere) {
  const Basis1D b = makeBasis("bellq");
  for (int i = -1200; i <= 1200; ++i) {
    const double x = i / 1000.0;
    ASSERT_NEAR(b(x), bellqFormula(x), 1e-15) << x;
  }
  EXPECT_EQ(bellqFormula(0), 1);
  EXPECT_EQ(bellqFormula(0.5), 0.5);
  EXPECT_EQ(bellqFormula(1), 0);
  // C1: the derivative is continuous at the joins -1, -1/2, 1/2, 1.
  for (double k : {-1.0, -0.5, 0.5, 1.0})
    EXPECT_NEAR(b.function().derivative(k - 1e-9), b.function().derivative(k + 1e-9), 1e-7);
}

TEST(Bases, IntegralOneAndPartitionOfUnity) {
  for (const std::string& name : basisNames()) {
    const Basis1D b = makeBasis(name);
    EXPECT_NEAR(b.integral(), 1, 1e-14) << name;
    EXPECT_NEAR(simpson([&](double x) { return b(x); }, -4, 4, 1 << 16), 1, 1e-12) << name;
    for (int i = 0; i < 1000; ++i) {
      const double x = i / 1000.0;
      double sum = 0;
      for (int k = -3; k <= 3; ++k) sum += b(x - k);
      ASSERT_NEAR(sum, 1, 1e-14) << name << " at " << x;
    }
  }
}

TEST(Bases, SupportsAsDocumented) {
  EXPECT_EQ(makeBasis("box").support(), (std::pair<double, double>{-0.5, 0.5}));
  EXPECT_EQ(makeBasis("hat").support(), (std::pair<double, double>{-1, 1}));
  EXPECT_EQ(makeBasis("bellq").support(), (std::pair<double, double>{-1, 1}));
  EXPECT_EQ(makeBasis("hat")(0.25), 0.75);
  EXPECT_EQ(makeBasis("box")(0.5), 0.0);  // half-open: shifts tile the line exactly once
  EXPECT_EQ(makeBasis("box")(-0.5), 1.0);
}

TEST(Bases, UnknownNameListsTheKnownOnes) {
  try {
    makeBasis("gauss");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bellq"), std::string::npos);
  }
}

TEST(PiecewisePolynomial, AntiderivativeAndExtremes) {
  const Basis1D bellq = makeBasis("bellq");
  const PiecewisePolynomial& f = bellq.function();
  Rng rng(5);
  for (int i = 0; i < 100; ++i) {
    const double x = -1.5 + 3 * rng.uniform();
    const double numeric =
        simpson([&](double t) { return f(t); }, -1.5, x, 20000);  // x is off-grid: 1e-9
    ASSERT_NEAR(f.antiderivative(x), numeric, 1e-9);
  }
  EXPECT_DOUBLE_EQ(f.maxValue(), 1.0);
  EXPECT_DOUBLE_EQ(f.minValue(), 0.0);
  EXPECT_EQ(f(-1.5), 0.0);
  EXPECT_EQ(f(1.0), 0.0);
}

}  // namespace luxfield
