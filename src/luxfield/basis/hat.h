#pragma once
#include "luxfield/basis/basis.h"
namespace luxfield {
// phi(x) = 1 - |x| on [-1, 1]: the linear B-spline (quadrilinear interpolation in 4D).
Basis1D makeHatBasis();
}  // namespace luxfield
