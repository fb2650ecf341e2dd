#include "luxfield/basis/bellq.h"

#include <cmath>

namespace luxfield {

double bellqFormula(double x) {
  const double a = std::abs(x);
  if (a <= 0.5) return 1 - 2 * x * x;
  if (a <= 1) return 2 * (a - 1) * (a - 1);
  return 0;
}

Basis1D makeBellqBasis() {
  // Local coordinates t from each piece's left end:
  //  [-1, -1/2): 2 (x + 1)^2 = 2 t^2
  //  [-1/2, 1/2): 1 - 2 x^2 = 1 - 2 (t - 1/2)^2 = 1/2 + 2 t - 2 t^2
  //  [1/2, 1):   2 (x - 1)^2 = 2 (t - 1/2)^2 = 1/2 - 2 t + 2 t^2
  return Basis1D("bellq",
                 "C1 piecewise-quadratic bell (Goesele et al. 2003, Eq. 9), support [-1, 1]",
                 PiecewisePolynomial({-1.0, -0.5, 0.5, 1.0},
                                     {{0.0, 0.0, 2.0}, {0.5, 2.0, -2.0}, {0.5, -2.0, 2.0}}),
                 DualSpec{});  // C1 quadratic on [-2, 2], 4 knots a step, minimum norm
}

}  // namespace luxfield
