// Piecewise polynomials with compact support: the common representation of every primal
// basis function and every computed dual. Piece i lives on [b_i, b_{i+1}) and is stored in
// its local coordinate t = x - b_i as sum_k c_ik t^k. Outside [b_0, b_n) the function is 0.
// Integrals, antiderivatives and derivatives are therefore exact.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace luxfield {

class PiecewisePolynomial {
 public:
  PiecewisePolynomial() = default;
  // breaks: strictly increasing, size = coeffs.size() + 1; every piece has the same degree.
  PiecewisePolynomial(std::vector<double> breaks, std::vector<std::vector<double>> coeffs);

  double operator()(double x) const { return eval(x); }
  double eval(double x) const;
  double derivative(double x, int order = 1) const;
  // Integral over (-inf, x]: 0 left of the support, integral() right of it.
  double antiderivative(double x) const;
  double integral() const { return cumulative_.empty() ? 0 : cumulative_.back(); }
  double integral(double a, double b) const { return antiderivative(b) - antiderivative(a); }

  std::pair<double, double> support() const { return {breaks_.front(), breaks_.back()}; }
  const std::vector<double>& breaks() const { return breaks_; }
  size_t pieceCount() const { return coeffs_.size(); }
  const std::vector<double>& pieceCoefficients(size_t i) const { return coeffs_[i]; }
  int degree() const { return coeffs_.empty() ? 0 : static_cast<int>(coeffs_[0].size()) - 1; }
  bool empty() const { return coeffs_.empty(); }

  // Extremes over the support (exact: endpoints and stationary points of every piece).
  double maxValue() const;
  double minValue() const;

 private:
  // Index of the piece containing x, or -1 outside [b_0, b_n).
  long pieceIndex(double x) const;

  std::vector<double> breaks_;
  std::vector<std::vector<double>> coeffs_;
  std::vector<double> cumulative_;  // integral from b_0 to b_i
};

}  // namespace luxfield
