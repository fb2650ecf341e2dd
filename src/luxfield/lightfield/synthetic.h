// Light fields whose true radiance is known: they lie exactly in the span of the exact basis
// (Eq. 6), L(u, v, s, t) = R^4 / d^2 sum_ij phi_ij(u, v) l_ij(s, t), with l_ij constant on each
// M pixel of view (i, j)'s window. By biorthogonality their measurements are E_ij = du dv l_ij
// (Eq. 7), so the exact reconstruction must return L to rounding error. Used by tests,
// benchmarks and `luxfield synth`.
#pragma once

#include <functional>

#include "luxfield/lightfield/lightfield.h"

namespace luxfield {

// l(u_i, v_j, s, t) at the view's filter centre and the pixel's centre.
using CoefficientFunction = std::function<Color(double ui, double vj, double s, double t)>;

LightField makeSpanLightField(const LightFieldGeometry& g, const LightFieldInfo& info,
                              const CoefficientFunction& l,
                              StorageKind storage = StorageKind::Float32);

// A beam: radiance from a disc of `apertureRadius` on S, with a Gaussian angular profile of
// `spreadRadians` around a direction tilted by (tiltX, tiltY) radians, white, peak radiance 1.
CoefficientFunction beamCoefficients(double apertureRadius, double spreadRadians, double d,
                                     double tiltX = 0, double tiltY = 0);

}  // namespace luxfield
