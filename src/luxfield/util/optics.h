// Geometric optics of one interface, shared by the luminaire models (reflectors, lenses, cover
// glass) and the renderer's materials (mirror, dielectric).
#pragma once

#include <optional>

#include "luxfield/util/math.h"

namespace luxfield {

Vec3 reflect(Vec3 d, Vec3 n);  // d incoming, n unit normal (either side)
// Refraction of unit d through a surface with unit normal n (either side), relative index
// eta = n_incident / n_transmitted; nothing on total internal reflection.
std::optional<Vec3> refract(Vec3 d, Vec3 n, double eta);
// Unpolarized Fresnel reflectance at a dielectric interface, cosI = |cos| of the incident angle.
double fresnelDielectric(double cosI, double eta);

}  // namespace luxfield
