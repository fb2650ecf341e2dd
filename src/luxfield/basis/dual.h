// The biorthogonal dual of a basis, computed numerically (docs/METHOD.md, Eq. 4):
//
//   integral phiDual(x) phi(x - k) dx = delta_k      for every integer shift k,
//   sum_k phiDual(x - k) = 1                         for every x (partition of unity),
//
// sought in a finite space of compactly supported piecewise polynomials (DualSpec). Both
// conditions are linear in the unknown piece coefficients, as are the continuity conditions
// that define the space; among all solutions the one that minimises the chosen quadratic
// criterion (DualCriterion) is taken. docs/BASES.md explains the choice for each basis.
#pragma once

#include "luxfield/basis/basis.h"

namespace luxfield {

struct DualSolution {
  PiecewisePolynomial phiDual;
  DualSpec spec;
  int unknowns = 0;        // coefficients in the space
  int constraintRank = 0;  // independent linear conditions
  int freedom = 0;         // unknowns - rank: what the criterion chose among
  double criterionValue = 0;
  // Checks on the result with exact piecewise integration (quadrature.h):
  double biorthogonalityError = 0;  // max_k |integral phiDual phi_k - delta_k|
  double partitionError = 0;        // max_x |sum_k phiDual(x - k) - 1| over a dense sample
};

// Fails (Error) when the space holds no dual, saying which setting to enlarge.
DualSolution solveDual(const Basis1D& primal, const DualSpec& spec);
inline DualSolution solveDual(const Basis1D& primal) {
  return solveDual(primal, primal.defaultDualSpec());
}

// max_k |integral f(x) g(x - k) dx - delta_k| with exact piecewise Gauss-Legendre integration.
double biorthogonalityError(const PiecewisePolynomial& f, const PiecewisePolynomial& g);
// max over a dense sample of x in [0, 1) of |sum_k f(x - k) - 1|.
double partitionOfUnityError(const PiecewisePolynomial& f, int samples = 4001);

// A primal basis together with its dual: what measurement and reconstruction need.
struct BasisPair {
  Basis1D primal;
  DualSolution dual;
  // One grid step in units of the dual's width: grid step = dual width / dualWidthInSteps().
  double dualWidthInSteps() const {
    const auto [lo, hi] = dual.phiDual.support();
    return hi - lo;
  }
};

BasisPair makeBasisPair(const std::string& name);
BasisPair makeBasisPair(const std::string& name, const DualSpec& spec);

}  // namespace luxfield
