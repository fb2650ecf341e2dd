#include "luxfield/sampling/chisquare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <fmt/format.h>

#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"

namespace luxfield {

double regularizedGammaQ(double a, double x) {
  if (!(a > 0) || !(x >= 0))
    fail("regularizedGammaQ: needs a > 0 and x >= 0 (a = {}, x = {})", a, x);
  if (x == 0) return 1;
  const double logPrefix = a * std::log(x) - x - std::lgamma(a);
  constexpr double kEps = 1e-15;
  if (x < a + 1) {
    // P(a, x) = e^-x x^a / Gamma(a + 1) * sum x^n / ((a + 1) ... (a + n))
    double term = 1 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * kEps) break;
    }
    return std::max(0.0, 1 - sum * std::exp(logPrefix));
  }
  // Lentz's continued fraction for Q(a, x).
  constexpr double kTiny = 1e-300;
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < kEps) break;
  }
  return std::exp(logPrefix) * h;
}

std::string ChiSquareResult::summary() const {
  return fmt::format(
      "chi2 = {:.2f}, dof = {}, p = {:.4g}, pooled bins = {}{}", statistic, degreesOfFreedom,
      pValue, pooledBins,
      outsideMass > 0 ? fmt::format(", {} samples where none are expected", outsideMass) : "");
}

ChiSquareResult chiSquareTest(std::span<const double> observed, std::span<const double> expected,
                              double minExpected) {
  if (observed.size() != expected.size())
    fail("chi-square: {} observed bins, {} expected", observed.size(), expected.size());
  ChiSquareResult r;
  std::vector<std::pair<double, double>> bins;  // (observed, expected) after pooling
  double poolObs = 0, poolExp = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] <= 0) {
      r.outsideMass += observed[i];
      continue;
    }
    if (expected[i] < minExpected) {
      poolObs += observed[i];
      poolExp += expected[i];
      ++r.pooledBins;
    } else {
      bins.emplace_back(observed[i], expected[i]);
    }
  }
  if (poolExp >= minExpected || (bins.empty() && poolExp > 0)) {
    bins.emplace_back(poolObs, poolExp);
  } else if (poolExp > 0) {
    auto smallest = std::min_element(bins.begin(), bins.end(),
                                     [](auto& a, auto& b) { return a.second < b.second; });
    smallest->first += poolObs;
    smallest->second += poolExp;
  }
  if (r.outsideMass > 0) {
    r.statistic = std::numeric_limits<double>::infinity();
    r.pValue = 0;
    return r;
  }
  for (const auto& [o, e] : bins) r.statistic += (o - e) * (o - e) / e;
  r.degreesOfFreedom = static_cast<int>(bins.size()) - 1;
  r.pValue =
      r.degreesOfFreedom > 0 ? regularizedGammaQ(0.5 * r.degreesOfFreedom, 0.5 * r.statistic) : 1.0;
  return r;
}

double sidakLevel(double alpha, int tests) {
  if (!(alpha > 0 && alpha < 1) || tests < 1) fail("sidakLevel: alpha in (0, 1) and tests >= 1");
  return 1 - std::pow(1 - alpha, 1.0 / tests);
}

ChiSquareResult chiSquareDirections(const DirectionSampler& sample, const DirectionPdf& pdf,
                                    const DirectionTest& t) {
  const size_t bins = static_cast<size_t>(t.cosBins) * static_cast<size_t>(t.phiBins);
  auto binOf = [&](Vec3 w) {
    const double z = std::clamp(w.z, -1.0, 1.0);
    double phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    const int i = std::min(t.cosBins - 1, static_cast<int>((z + 1) / 2 * t.cosBins));
    const int j = std::min(t.phiBins - 1, static_cast<int>(phi / (2 * kPi) * t.phiBins));
    return static_cast<size_t>(i) * static_cast<size_t>(t.phiBins) + static_cast<size_t>(j);
  };
  std::vector<double> observed(bins, 0.0), expected(bins, 0.0);
  Rng rng(t.seed);
  for (int64_t s = 0; s < t.samples; ++s) {
    const double u1 = rng.uniform();
    const Vec2 u2(rng.uniform(), rng.uniform());
    if (const std::optional<Vec3> w = sample(u1, u2)) observed[binOf(*w)] += 1;
  }
  // d omega = d(cos theta) d phi: the midpoint rule in those coordinates integrates the pdf over
  // the bin.
  const double dz = 2.0 / t.cosBins, dphi = 2 * kPi / t.phiBins;
  const int q = t.quadrature;
  for (int i = 0; i < t.cosBins; ++i)
    for (int j = 0; j < t.phiBins; ++j) {
      double sum = 0;
      for (int a = 0; a < q; ++a)
        for (int b = 0; b < q; ++b) {
          const double z = -1 + dz * (i + (a + 0.5) / q), phi = dphi * (j + (b + 0.5) / q);
          const double r = std::sqrt(std::max(0.0, 1 - z * z));
          sum += pdf(Vec3(r * std::cos(phi), r * std::sin(phi), z));
        }
      expected[static_cast<size_t>(i) * static_cast<size_t>(t.phiBins) + static_cast<size_t>(j)] =
          sum * dz * dphi / (q * q) * static_cast<double>(t.samples);
    }
  return chiSquareTest(observed, expected);
}

}  // namespace luxfield
