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

// Generalized Gauss-Laguerre rule: integral over [0, inf) of x^alpha e^-x f(x) dx, n nodes
// (Golub-Welsch: the eigenvalues of the Jacobi matrix); weights positive.
QuadratureRule gaussLaguerre(int n, double alpha);

// 1 / z^2 ~ sum_k w_k exp(-t_k z) on [z0, z1] (0 < z0 <= z1): the Laplace representation
// 1 / z^2 = integral t e^{-t z} dt discretized by a Gauss-Laguerre rule around a reference point,
// with the fewest terms (up to 20) whose maximum relative error on a dense check of [z0, z1] is
// below tol. Positive weights, so no cancellation. Makes d^2 / (d^2 + a^2 + b^2)^2 separable in a
// and b.
struct ExpSum {
  std::vector<double> w, t;
  double maxRelativeError = 0;
  double operator()(double z) const;
};
ExpSum inverseSquareExpSum(double z0, double z1, double tol);

}  // namespace luxfield
