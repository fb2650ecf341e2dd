#include "luxfield/util/quadrature.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>

#include "luxfield/util/error.h"
#include "luxfield/util/math.h"

namespace luxfield {

const QuadratureRule& gaussLegendre(int n) {
  LUXFIELD_CHECK(n >= 1 && n <= 256);
  static std::mutex mutex;
  static std::map<int, QuadratureRule> cache;
  std::lock_guard lock(mutex);
  if (auto it = cache.find(n); it != cache.end()) return it->second;
  QuadratureRule rule;
  rule.nodes.resize(static_cast<size_t>(n));
  rule.weights.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));  // Tricomi's initial guess
    double dp = 0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    rule.nodes[static_cast<size_t>(i)] = x;
    rule.weights[static_cast<size_t>(i)] = 2 / ((1 - x * x) * dp * dp);
  }
  return cache.emplace(n, std::move(rule)).first->second;
}

double integrateGauss(const std::function<double(double)>& f, double a, double b, int n) {
  const QuadratureRule& r = gaussLegendre(n);
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  double sum = 0;
  for (size_t i = 0; i < r.nodes.size(); ++i) sum += r.weights[i] * f(mid + half * r.nodes[i]);
  return sum * half;
}

double integratePiecewise(const std::function<double(double)>& f, double a, double b,
                          std::vector<double> breakpoints, int n) {
  if (!(b > a)) return 0;
  breakpoints.push_back(a);
  breakpoints.push_back(b);
  std::sort(breakpoints.begin(), breakpoints.end());
  double sum = 0;
  for (size_t i = 0; i + 1 < breakpoints.size(); ++i) {
    const double lo = std::max(a, breakpoints[i]), hi = std::min(b, breakpoints[i + 1]);
    if (hi > lo) sum += integrateGauss(f, lo, hi, n);
  }
  return sum;
}

}  // namespace luxfield
