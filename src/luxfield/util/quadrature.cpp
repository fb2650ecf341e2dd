#include "luxfield/util/quadrature.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include <Eigen/Dense>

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

QuadratureRule gaussLaguerre(int n, double alpha) {
  LUXFIELD_CHECK(n >= 1 && n <= 64 && alpha > -1);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    J(i, i) = 2 * i + alpha + 1;
    if (i > 0) J(i, i - 1) = J(i - 1, i) = std::sqrt(i * (i + alpha));
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(J);
  QuadratureRule rule;
  const double mu0 = std::tgamma(alpha + 1);
  for (int i = 0; i < n; ++i) {
    rule.nodes.push_back(eig.eigenvalues()(i));
    rule.weights.push_back(mu0 * eig.eigenvectors()(0, i) * eig.eigenvectors()(0, i));
  }
  return rule;
}

double ExpSum::operator()(double z) const {
  double sum = 0;
  for (size_t k = 0; k < w.size(); ++k) sum += w[k] * std::exp(-t[k] * z);
  return sum;
}

ExpSum inverseSquareExpSum(double z0, double z1, double tol) {
  LUXFIELD_CHECK(z0 > 0 && z1 >= z0);
  auto maxError = [&](const ExpSum& e) {
    double worst = 0;
    for (int i = 0; i <= 400; ++i) {
      const double z = z0 + (z1 - z0) * i / 400.0;
      worst = std::max(worst, std::abs(e(z) * z * z - 1));
    }
    return worst;
  };
  ExpSum best;
  best.maxRelativeError = std::numeric_limits<double>::infinity();
  for (int n = 1; n <= 20; ++n) {
    const QuadratureRule rule = gaussLaguerre(n, 1);
    // 1/z^2 = (1/zr^2) integral tau e^-tau e^{-tau (z/zr - 1)} dtau: a reference zr in [z0, z1].
    for (int r = 0; r <= 40; ++r) {
      const double zr = z0 * std::pow(z1 / z0, r / 40.0) * (1 + 0.5 * r / 40.0);
      ExpSum e;
      for (size_t k = 0; k < rule.nodes.size(); ++k) {
        e.t.push_back(rule.nodes[k] / zr);
        e.w.push_back(rule.weights[k] * std::exp(rule.nodes[k]) / (zr * zr));
      }
      e.maxRelativeError = maxError(e);
      if (e.maxRelativeError < best.maxRelativeError) best = e;
    }
    if (best.maxRelativeError < tol) break;
  }
  return best;
}

}  // namespace luxfield
