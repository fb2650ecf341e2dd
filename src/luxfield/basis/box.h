#pragma once
#include "luxfield/basis/basis.h"
namespace luxfield {
// phi(x) = 1 on [-1/2, 1/2), one grid step wide: orthonormal, so its dual is itself.
Basis1D makeBoxBasis();
}  // namespace luxfield
