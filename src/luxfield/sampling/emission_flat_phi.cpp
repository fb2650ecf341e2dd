// The emission sampler's basis function in flat arrays (EmissionSampler::FlatPhi, emission.h):
// phi and its antiderivative, evaluated several times a photon, and F(x) = target solved on
// them; the same values as the basis's PiecewisePolynomial to rounding.
#include "luxfield/sampling/emission.h"
#include "luxfield/sampling/emission_internal.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/error.h"

namespace luxfield {

namespace {

// A polynomial's coefficients re-expanded about a point delta further on:
// sum_k p_k (t + delta)^k = sum_j t^j sum_{k >= j} binom(k, j) delta^(k - j) p_k.
void shiftPolynomial(const std::vector<double>& p, double delta, size_t c, double* v) {
  for (size_t j = 0; j < c; ++j) {
    double sum = 0, binomial = 1, power = 1;  // binom(k, j) and delta^(k - j) for k = j
    for (size_t k = j; k < c; ++k) {
      sum += binomial * power * p[k];
      binomial = binomial * static_cast<double>(k + 1) / static_cast<double>(k + 1 - j);
      power *= delta;
    }
    v[j] = sum;
  }
}

}  // namespace

void EmissionSampler::FlatPhi::build(const PiecewisePolynomial& phi) {
  const std::vector<double>& own = phi.breaks();
  lo = own.front();
  hi = own.back();
  C = phi.degree() + 1;
  const size_t c = static_cast<size_t>(C);
  // The pieces: phi's own, or the cells of a uniform grid through every break (at most 64),
  // each with the polynomial of phi's piece it lies in, re-expanded about the cell's start.
  double width = hi - lo;
  for (size_t i = 0; i + 1 < own.size(); ++i) width = std::min(width, own[i + 1] - own[i]);
  const double cells = std::round((hi - lo) / width);
  bool uniform = cells >= 1 && cells <= 64;
  for (size_t i = 0; i < own.size() && uniform; ++i) {
    const double k = (own[i] - lo) / width;
    uniform = std::abs(k - std::round(k)) <= 1e-9;
  }
  std::vector<size_t> source;  // per piece: phi's piece
  if (uniform) {
    breaks.clear();
    for (int k = 0; k < static_cast<int>(cells); ++k) breaks.push_back(lo + k * width);
    breaks.push_back(hi);
    for (size_t k = 0; k + 1 < breaks.size(); ++k) {
      size_t i = 0;
      while (i + 2 < own.size() && own[i + 1] <= breaks[k] + 1e-9 * width) ++i;
      source.push_back(i);
    }
    inverseCellWidth = cells / (hi - lo);
  } else {
    breaks = own;
    for (size_t i = 0; i + 1 < own.size(); ++i) source.push_back(i);
    inverseCellWidth = 0;
  }
  pieces = static_cast<int>(source.size());
  const size_t count = source.size();
  value.assign(count * c, 0.0);
  integral.assign(count * (c + 1), 0.0);
  double cumulative = 0;
  for (size_t i = 0; i < count; ++i) {
    const std::vector<double>& p = phi.pieceCoefficients(source[i]);
    double* v = &value[i * c];
    shiftPolynomial(p, breaks[i] - own[source[i]], c, v);
    double* a = &integral[i * (c + 1)];
    a[0] = cumulative;
    for (size_t k = 0; k < c; ++k) a[k + 1] = v[k] / static_cast<double>(k + 1);
    const double h = breaks[i + 1] - breaks[i];
    double F = 0;
    for (size_t k = c + 1; k-- > 1;) F = F * h + a[k];
    cumulative += F * h;
  }
  total = cumulative;
}

void EmissionSampler::FlatPhi::both(double x, double& v, double& F) const {
  if (!(x > lo)) {
    v = F = 0;
    return;
  }
  if (x >= hi) {
    v = 0;
    F = total;
    return;
  }
  const int i = piece(x);
  const size_t c = static_cast<size_t>(C), pi = static_cast<size_t>(i);
  const double t = x - breaks[pi], *p = &value[pi * c], *a = &integral[pi * (c + 1)];
  v = 0;
  double g = 0;
  for (size_t k = c; k-- > 0;) {
    v = v * t + p[k];
    g = g * t + a[k + 1];
  }
  F = a[0] + g * t;
}

double EmissionSampler::FlatPhi::solve(double target, double a, double b, double start) const {
  double lower = a, upper = b, x = start >= a && start <= b ? start : 0.5 * (a + b);
  for (int it = 0; it < 100; ++it) {
    double slope = 0, F = 0;
    both(x, slope, F);
    const double f = F - target;
    if (f > 0)
      upper = x;
    else
      lower = x;
    if (std::abs(f) <= 1e-15 || upper - lower <= 1e-15 * std::max(1.0, std::abs(x))) break;
    double next = slope > 0 ? x - f / slope : 0.5 * (lower + upper);
    if (!(next > lower && next < upper)) next = 0.5 * (lower + upper);
    // A Newton step this small leaves an error of the order of its square: done.
    const bool converged = slope > 0 && std::abs(next - x) <= 1e-9 * (b - a);
    x = next;
    if (converged) break;
  }
  return std::clamp(x, a, b);
}

}  // namespace luxfield
