#include "luxfield/basis/piecewise.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "luxfield/util/error.h"

namespace luxfield {
namespace {

double evalPoly(const std::vector<double>& c, double t) {
  double v = 0;
  for (size_t k = c.size(); k-- > 0;) v = v * t + c[k];
  return v;
}

// k-th derivative of sum c_j t^j.
std::vector<double> derivePoly(const std::vector<double>& c, int order) {
  std::vector<double> d = c;
  for (int o = 0; o < order; ++o) {
    if (d.size() <= 1) return {0.0};
    std::vector<double> n(d.size() - 1);
    for (size_t j = 1; j < d.size(); ++j) n[j - 1] = static_cast<double>(j) * d[j];
    d = std::move(n);
  }
  return d;
}

// Integral of sum c_j t^j from 0 to t.
double integratePoly(const std::vector<double>& c, double t) {
  double v = 0;
  for (size_t k = c.size(); k-- > 0;) v = v * t + c[k] / static_cast<double>(k + 1);
  return v * t;
}

}  // namespace

PiecewisePolynomial::PiecewisePolynomial(std::vector<double> breaks,
                                         std::vector<std::vector<double>> coeffs)
    : breaks_(std::move(breaks)), coeffs_(std::move(coeffs)) {
  LUXFIELD_CHECK(!coeffs_.empty() && breaks_.size() == coeffs_.size() + 1);
  for (size_t i = 0; i + 1 < breaks_.size(); ++i) LUXFIELD_CHECK(breaks_[i] < breaks_[i + 1]);
  for (const auto& c : coeffs_) LUXFIELD_CHECK(c.size() == coeffs_[0].size() && !c.empty());
  cumulative_.assign(breaks_.size(), 0.0);
  for (size_t i = 0; i < coeffs_.size(); ++i)
    cumulative_[i + 1] = cumulative_[i] + integratePoly(coeffs_[i], breaks_[i + 1] - breaks_[i]);
}

long PiecewisePolynomial::pieceIndex(double x) const {
  if (coeffs_.empty() || !(x >= breaks_.front()) || !(x < breaks_.back())) return -1;
  const auto it = std::upper_bound(breaks_.begin(), breaks_.end(), x);
  return static_cast<long>(it - breaks_.begin()) - 1;
}

double PiecewisePolynomial::eval(double x) const {
  const long i = pieceIndex(x);
  return i < 0 ? 0.0
               : evalPoly(coeffs_[static_cast<size_t>(i)], x - breaks_[static_cast<size_t>(i)]);
}

double PiecewisePolynomial::derivative(double x, int order) const {
  const long i = pieceIndex(x);
  if (i < 0) return 0.0;
  return evalPoly(derivePoly(coeffs_[static_cast<size_t>(i)], order),
                  x - breaks_[static_cast<size_t>(i)]);
}

double PiecewisePolynomial::antiderivative(double x) const {
  if (coeffs_.empty() || !(x > breaks_.front())) return 0.0;
  if (x >= breaks_.back()) return cumulative_.back();
  const auto i = static_cast<size_t>(pieceIndex(x));
  return cumulative_[i] + integratePoly(coeffs_[i], x - breaks_[i]);
}

double PiecewisePolynomial::maxValue() const {
  double best = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < coeffs_.size(); ++i) {
    const double h = breaks_[i + 1] - breaks_[i];
    std::vector<double> candidates = {0.0, h};
    const std::vector<double> d = derivePoly(coeffs_[i], 1);
    // Stationary points of pieces up to cubic (derivative up to quadratic); higher degrees
    // fall back to dense sampling.
    if (d.size() == 2 && d[1] != 0)
      candidates.push_back(-d[0] / d[1]);
    else if (d.size() == 3 && d[2] != 0) {
      const double disc = d[1] * d[1] - 4 * d[2] * d[0];
      if (disc >= 0) {
        candidates.push_back((-d[1] + std::sqrt(disc)) / (2 * d[2]));
        candidates.push_back((-d[1] - std::sqrt(disc)) / (2 * d[2]));
      }
    } else if (d.size() > 3) {
      for (int k = 1; k < 256; ++k) candidates.push_back(h * k / 256.0);
    }
    for (double t : candidates)
      if (t >= 0 && t <= h) best = std::max(best, evalPoly(coeffs_[i], t));
  }
  return best;
}

double PiecewisePolynomial::minValue() const {
  std::vector<std::vector<double>> negated = coeffs_;
  for (auto& c : negated)
    for (double& v : c) v = -v;
  return -PiecewisePolynomial(breaks_, negated).maxValue();
}

}  // namespace luxfield
