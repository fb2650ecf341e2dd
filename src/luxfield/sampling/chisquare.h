// Pearson's chi-square goodness-of-fit test as Mitsuba 3 runs it on its samplers: observed
// counts against expected counts (the density integrated over each bin, times the sample
// count), bins with a low expectation pooled, and the p-value from the regularised upper
// incomplete gamma function. A sampler passes when p exceeds the significance level after the
// Sidak correction for the number of tests run.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "luxfield/util/math.h"

namespace luxfield {

// Q(a, x) = Gamma(a, x) / Gamma(a): series for x < a + 1, continued fraction otherwise
// (relative accuracy ~1e-14).
double regularizedGammaQ(double a, double x);

struct ChiSquareResult {
  double statistic = 0;
  int degreesOfFreedom = 0;
  double pValue = 1;
  int pooledBins = 0;      // bins merged because their expectation was below the minimum
  double outsideMass = 0;  // observations in bins whose expectation is 0 (a sampler error)
  std::string summary() const;
};

// Observed and expected counts per bin (same length; the expectations sum to about the number
// of samples). Bins expecting fewer than minExpected are pooled into one (kept when the pool
// reaches minExpected, else merged into the smallest regular bin). An observation in a bin of
// expectation 0 makes p = 0.
ChiSquareResult chiSquareTest(std::span<const double> observed, std::span<const double> expected,
                              double minExpected = 5);

// The per-test significance for an overall level alpha over `tests` independent tests.
double sidakLevel(double alpha, int tests);

// Any (sample, pdf) pair of directions, tested as Mitsuba 3 tests its warps and BSDFs: `samples`
// draws of sample(u1, u2) (three uniform numbers; empty for a sample that fails, which the pdf
// must not count either) binned over the sphere in cosBins equal steps of cos(theta) x phiBins
// of phi, against N times the solid-angle pdf integrated over each bin (a quadrature x quadrature
// midpoint rule in (cos theta, phi), exact for the bins' measure).
struct DirectionTest {
  int cosBins = 20, phiBins = 40;
  int64_t samples = 400000;
  int quadrature = 12;
  uint64_t seed = 1;
};
using DirectionSampler = std::function<std::optional<Vec3>(double u1, Vec2 u2)>;
using DirectionPdf = std::function<double(Vec3)>;
ChiSquareResult chiSquareDirections(const DirectionSampler& sample, const DirectionPdf& pdf,
                                    const DirectionTest& t = {});

}  // namespace luxfield
