#include "luxfield/basis/hat.h"

namespace luxfield {

Basis1D makeHatBasis() {
  // Pieces in local coordinates: t = x + 1 on [-1, 0): t; t = x on [0, 1): 1 - t.
  return Basis1D("hat", "linear B-spline (tent), support [-1, 1]",
                 PiecewisePolynomial({-1.0, 0.0, 1.0}, {{0.0, 1.0}, {1.0, -1.0}}),
                 DualSpec{});  // C1 quadratic on [-2, 2], 4 knots a step, minimum norm
}

}  // namespace luxfield
