// Irradiance of a light field on a plane z = distance (from the front reference plane),
// parallel to S, centred on (centre.x, centre.y). Image column grows with x, row with -y
// (row 0 is the top, as seen from behind the luminaire looking along +z). Each pixel holds the
// mean irradiance over its area (W/m^2 for radiometric data).
//
// Exact method. Parametrize the rays reaching point x of the plane P (at distance D = z - zS
// beyond S) by their point u on S; they cross M at s = u + (x - u) d / D. With Eq. 8 the
// geometric terms cancel exactly:
//   E_P(x) = integral L cos^2 / R_P^2 du dv = d^2 / (D^2 du dv) sum_mn integral phi_mn(u, v)
//   E_mn(s(u, x)) du dv.
// E_mn is constant on each M pixel, so the integral splits over the preimages of the M pixels,
// is separable in (u, x) and (v, y), and each piece is an integral of the piecewise-polynomial
// basis times a piecewise-linear overlap length: exact with Gauss-Legendre on its pieces.
//
// Approximate method (Eq. 16): no such cancellation; the radiance is integrated by
// Gauss-Legendre quadrature over S (`quadrature` nodes per half grid step and axis) at
// `supersample` x `supersample` points per pixel. Much slower; accuracy set by the two options.
#pragma once

#include "luxfield/image/image.h"
#include "luxfield/image/tonemap.h"
#include "luxfield/lightfield/lightfield.h"

namespace luxfield {

struct ProjectionSpec {
  double distance = 0.75;            // z of the plane, metres from the front reference plane
  double width = 1.2, height = 1.2;  // metres
  int resX = 256, resY = 256;
  Vec2 centre{0, 0};
  Reconstruction method = Reconstruction::Exact;
  int quadrature = 3;            // approx only
  int supersample = 2;           // approx only
  bool clamp = true;             // clamp negative irradiance (from negative coefficients) at 0
  bool forceQuadrature = false;  // integrate the exact method by quadrature too (for checks)
};

Image project(const LightField& lf, const ProjectionSpec& spec);

// Writes the projection: .exr and .pfm hold linear float irradiance; .png is tone-mapped
// (docs/FORMAT.md: scaled so the 99.5th percentile of the luminance is 1, times 2^exposure,
// clamped, sRGB-encoded, 8 bit).
// Every view of a light field side by side as a picture (view (0, 0) at the bottom left, rows of
// each window from the bottom), `gap` black pixels apart, clamped at 0.
Image viewMosaic(const LightField& lf, int gap);

void writeProjection(const std::filesystem::path& path, const Image& irradiance,
                     double exposure = 0);

}  // namespace luxfield
