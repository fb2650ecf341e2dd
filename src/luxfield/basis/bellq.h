#pragma once
#include "luxfield/basis/basis.h"
namespace luxfield {
// The paper's C1 piecewise-quadratic basis (docs/METHOD.md, Eq. 9):
//   phi(x) = 1 - 2 x^2         |x| <= 1/2
//            2 (|x| - 1)^2     1/2 < |x| <= 1
//            0                 otherwise
// Support [-1, 1], integral 1, shifts sum to one. Its dual is sought on [-2, 2] (twice the
// width: "the filter spacing on S is 1/4 of the width of the dual filter").
Basis1D makeBellqBasis();
// Eq. 9 written out directly, for tests that check the piecewise representation.
double bellqFormula(double x);
}  // namespace luxfield
