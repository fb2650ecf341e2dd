// Every kind of light of a scene (docs/SCENE.md). World space, metres, radiometric RGB (W).
//   point:      intensity I (W/sr) at a point.
//   spot:       I times smoothstep(cos theta; cos outer, cos inner) around an axis.
//   area:       a one-sided quad of radiance L (also a surface of the scene: it absorbs).
//   ies:        a point light with an LM-63 profile (candela read as W/sr, times the scale),
//               placed by the transform of its luminaire frame (+z = the profile's nadir).
//   lightfield: a measured light field placed by the transform of its luminaire frame; its S
//               rectangle is the impostor: rays reaching it from the front see the exact
//               reconstruction (Eq. 8); light sampling picks a point of S by the emission's
//               position marginal and evaluates the reconstruction along the shadow ray.
//   luminaire:  a virtual luminaire traced directly (the ground truth inside a scene); its exit
//               rectangle on z = 0 is the impostor, sampled uniformly.
//   tm25:       a ray file as a source: emission only (photon tracing); the path tracer
//               cannot evaluate it and says so.
// Impostors (lightfield, luminaire) are seen from their front only and neither block nor
// reflect light, for every ray (Scene::forEachImpostor): the luminaire's body is not part of the
// scene.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "luxfield/image/color.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/render/accel.h"
#include "luxfield/sampling/emission.h"
#include "luxfield/util/rng.h"
#include "luxfield/util/warp.h"

namespace luxfield {

struct LightSample {
  Vec3 wi;          // unit, from the shading point towards the light
  double dist = 0;  // to the sampled point (infinite lights: none here)
  Color Li;         // incident radiance (delta lights: intensity / dist^2)
  double pdf = 0;   // solid angle at the shading point (delta lights: 1)
};

struct LightEmission {
  Vec3 origin, direction;  // direction unit
  Color power;             // flux estimate of this one sample (divide by the photon count)
};

class Light {
 public:
  virtual ~Light() = default;
  virtual std::string kind() const = 0;
  virtual bool delta() const { return false; }
  virtual std::optional<LightSample> sampleLi(Vec3 x, const Uniform3& u) const = 0;
  // The solid-angle pdf sampleLi would give for direction wi from x (for MIS); 0 for delta lights.
  virtual double pdfLi(Vec3 x, Vec3 wi) const = 0;
  // Analytic emitters (impostors): the nearest front hit before ray.tmax and its radiance.
  virtual bool hitImpostor(const Ray&, double& /*t*/, Color& /*Le*/) const { return false; }
  // Radiance of an area light's surface seen from direction -d (area lights only).
  virtual Color surfaceLe(Vec3 /*normal*/, Vec3 /*d*/) const { return {}; }
  virtual Color power() const = 0;
  // One emitted photon from four numbers u in [0, 1)^4, and from rng for any more the light needs
  // (a virtual luminaire traces its own paths through its optics, from rng alone). Photon tracing
  // gives u from a random stream or from a quasi-random sequence (PhotonNumbers), which covers
  // the light's rays evenly.
  virtual std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng& rng) const = 0;
  // The same with u from rng (the power tests).
  std::optional<LightEmission> sampleEmission(Rng& rng) const {
    const Uniform4 u = {rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()};
    return sampleEmission(u, rng);
  }
  // Many photons at once (photon tracing): the same as calling sampleEmission(u[i], rng) for each
  // in turn; measured light fields override it with their batched emission.
  virtual void sampleEmissions(std::span<const Uniform4> u, Rng& rng,
                               std::span<std::optional<LightEmission>> out) const {
    for (size_t i = 0; i < out.size(); ++i) out[i] = sampleEmission(u[i], rng);
  }
  virtual bool pathTraceable() const { return true; }
};

std::unique_ptr<Light> makePointLight(Vec3 position, Color intensity);
std::unique_ptr<Light> makeSpotLight(Vec3 position, Vec3 axis, Color intensity, double outerRadians,
                                     double innerRadians);
std::unique_ptr<Light> makeAreaLight(Vec3 corner, Vec3 edge1, Vec3 edge2, Color radiance);
// tint: the colour of the emitted light (an LM-63 profile is grey).
std::unique_ptr<Light> makeIesLight(std::shared_ptr<const IesProfile> profile,
                                    const Transform& toWorld, double scale,
                                    Color tint = Color(1.0));
// A measured light replaced by its own far field (`render --far-field`): a point light at the
// photometric centre (the centre of S; of a ray file, its rays' start box) whose intensity is the
// far field `luxfield ies` writes for the same light (farFieldIes, farFieldIesOfRays: 1 degree
// bins), placed by the same transform, emitting the same flux (the light field's RGB flux; a ray
// file's flux into +z).
std::unique_ptr<Light> makeFarFieldLight(const EmissionSampler& sampler, const Transform& toWorld,
                                         double scale, uint64_t rays = 4000000, uint64_t seed = 1);
std::unique_ptr<Light> makeFarFieldLight(const RaySet& rays, const Transform& toWorld,
                                         double scale);
// The light field (and its sampler) must outlive the light.
std::unique_ptr<Light> makeLightFieldLight(std::shared_ptr<const LightField> lf,
                                           std::shared_ptr<const EmissionSampler> sampler,
                                           const Transform& toWorld, double scale);
std::unique_ptr<Light> makeLuminaireLight(std::shared_ptr<const Luminaire> lum,
                                          const Transform& toWorld, double scale);
std::unique_ptr<Light> makeTm25Light(std::shared_ptr<const RaySet> rays, const Transform& toWorld,
                                     double scale);

// Area light geometry for the scene's surfaces: the quad as two triangles.
struct QuadGeometry {
  Vec3 corner, e1, e2;
};
QuadGeometry areaLightQuad(const Light& light);

// Checks that a transform is rigid (rotation and translation: lights keep their units).
void requireRigid(const Transform& t, const std::string& what);

}  // namespace luxfield
