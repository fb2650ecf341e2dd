// Warps from the unit square to the shapes the renderer and the luminaire models sample, each
// with its density and its inverse, as Mitsuba 3's warp module (mitsuba/core/warp.h) gives them:
// sampleX(u) maps u in [0,1)^2 to a point, xPdf is the density of sampleX's output (per unit
// area, per steradian, or per unit projected solid angle where named so), and invertX(p) is the
// u with sampleX(u) == p. The chi-square tests of each against its pdf: sampling/sampling_test.cpp.
#pragma once

#include <array>

#include "luxfield/util/math.h"

namespace luxfield {

// Uniform random numbers in [0, 1): their own types, not colours or points.
using Uniform2 = std::array<double, 2>;
using Uniform3 = std::array<double, 3>;
using Uniform4 = std::array<double, 4>;

// The unit disc in polar form: r = sqrt(u.x), phi = 2 pi u.y; density 1 / pi.
Vec2 sampleUniformDisk(Vec2 u);
inline double uniformDiskPdf() { return 1 / kPi; }
Vec2 invertUniformDisk(Vec2 p);

// The unit sphere: z = 1 - 2 u.x, phi = 2 pi u.y; density 1 / (4 pi) per steradian.
Vec3 sampleUniformSphere(Vec2 u);
inline double uniformSpherePdf() { return 1 / (4 * kPi); }
Vec2 invertUniformSphere(Vec3 w);

// Directions within angle theta_max of +z, uniform in solid angle: z = 1 - u.x (1 - cos theta_max);
// density 1 / (2 pi (1 - cos theta_max)) inside the cone, 0 outside.
Vec3 sampleUniformCone(Vec2 u, double cosThetaMax);
double uniformConePdf(Vec3 w, double cosThetaMax);
Vec2 invertUniformCone(Vec3 w, double cosThetaMax);

// Cosine-weighted directions of the +z hemisphere (Malley: the disc lifted); density cos / pi per
// steradian (1 / pi per unit projected solid angle). The inverse maps w (w.z > 0) back.
Vec3 sampleCosineHemisphere(Vec2 u);
double cosineHemispherePdf(Vec3 w);
Vec2 invertCosineHemisphere(Vec3 w);

// Cosine-weighted directions within theta_max of +z (uniform in projected solid angle over the
// cone): z = sqrt(1 - u.x sin^2 theta_max); density cos / (pi sin^2 theta_max) per steradian.
Vec3 sampleCosineCone(Vec2 u, double sinThetaMax2);
double cosineConePdf(Vec3 w, double sinThetaMax2);
Vec2 invertCosineCone(Vec3 w, double sinThetaMax2);

}  // namespace luxfield
