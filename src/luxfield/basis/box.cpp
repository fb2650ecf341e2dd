#include "luxfield/basis/box.h"

namespace luxfield {

Basis1D makeBoxBasis() {
  // The dual space is piecewise constant (jumps allowed) on the box's own support; the
  // minimum-norm biorthogonal element there is the box itself (Cauchy-Schwarz).
  return Basis1D("box", "box (nearest neighbour), one grid step wide, support [-1/2, 1/2)",
                 PiecewisePolynomial({-0.5, 0.5}, {{1.0}}),
                 DualSpec{.halfWidth = 0.5,
                          .degree = 0,
                          .continuity = -1,
                          .knotsPerUnit = 2,
                          .criterion = DualCriterion::MinNorm});
}

}  // namespace luxfield
