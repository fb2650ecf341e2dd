// Materials (BSDFs) in the local shading frame (normal = +z). wo points away from the surface
// towards where the light goes (the camera side for paths from the camera), wi towards where it
// comes from; both unit. f excludes the cosine. Delta lobes (mirror, glass) are sampled only.
//   diffuse:    albedo / pi (a constant or a texture looked up at the hit's uv), cosine sampled.
//   mirror:     perfect specular reflection, reflectance R.
//   dielectric: smooth glass of index eta: Fresnel reflection and refraction (radiance scaled by
//               1 / eta^2 on entering, as radiance transport requires), chosen by Fresnel.
//   glossy:     a rough conductor, GGX microfacets (Walter et al. 2007) with Smith shadowing and
//               Schlick's Fresnel from the reflectance at normal incidence; roughness alpha;
//               sampled by the distribution of normals.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "luxfield/image/color.h"
#include "luxfield/image/image.h"
#include "luxfield/util/math.h"

namespace luxfield {

struct BsdfSample {
  Vec3 wi;
  Color f;  // BSDF value (for delta lobes: the lobe's weight divided by |cos|, so f |cos| / pdf
            // works)
  double pdf = 0;  // solid angle (1 for delta lobes)
  bool delta = false;
};

class Material {
 public:
  virtual ~Material() = default;
  virtual Color eval(Vec3 wo, Vec3 wi, Vec2 uv) const = 0;
  virtual double pdf(Vec3 wo, Vec3 wi, Vec2 uv) const = 0;
  virtual std::optional<BsdfSample> sample(Vec3 wo, Vec2 uv, double u1, Vec2 u2) const = 0;
  virtual bool delta() const { return false; }
  // Evaluated in a frame facing the incoming ray (true), or the surface's own (glass: inside and
  // outside differ).
  virtual bool twoSided() const { return true; }
  // Photons carry flux, not radiance: the factor that undoes a lobe's radiance scaling (glass:
  // eta^2 entering, 1 / eta^2 leaving, on refraction).
  virtual double photonScale(Vec3 /*wo*/, Vec3 /*wi*/) const { return 1; }
  // Diffuse reflectance (for photon maps: where photons are stored); 0 for purely specular.
  virtual Color albedo(Vec2 uv) const = 0;
  virtual std::string kind() const = 0;
};

std::unique_ptr<Material> makeDiffuse(Color albedo, std::shared_ptr<const Image> texture = nullptr);
std::unique_ptr<Material> makeMirror(Color reflectance);
std::unique_ptr<Material> makeDielectric(double eta, Color tint = Color(1));
std::unique_ptr<Material> makeGlossy(Color reflectance, double alpha);

}  // namespace luxfield
