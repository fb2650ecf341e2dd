// Gauss-Legendre quadrature: n nodes integrate polynomials of degree <= 2n - 1 exactly.
#pragma once

#include <functional>
#include <vector>

namespace luxfield {

struct QuadratureRule {
  std::vector<double> nodes, weights;  // on [-1, 1]
};

// Nodes by Newton iteration on the Legendre recurrence; cached per n.
const QuadratureRule& gaussLegendre(int n);

// Integral of f over [a, b] with the n-point rule.
double integrateGauss(const std::function<double(double)>& f, double a, double b, int n);

// Integral of f over [a, b] split at the given breakpoints (those inside (a, b)), n points per
// piece: exact for piecewise polynomials of degree <= 2n - 1 whose pieces end at the breakpoints.
double integratePiecewise(const std::function<double(double)>& f, double a, double b,
                          std::vector<double> breakpoints, int n);

}  // namespace luxfield
