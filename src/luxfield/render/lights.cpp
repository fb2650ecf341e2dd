#include "luxfield/render/lights.h"

#include "luxfield/photometry/export.h"

#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/rng.h"
#include "luxfield/util/warp.h"

namespace luxfield {

namespace {

double smoothstep(double x, double a, double b) {
  if (a == b) return x < a ? 0 : 1;
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

class PointLight final : public Light {
 public:
  PointLight(Vec3 p, Color I) : p_(p), I_(I) {}
  std::string kind() const override { return "point"; }
  bool delta() const override { return true; }
  std::optional<LightSample> sampleLi(Vec3 x, const Uniform3&) const override {
    const Vec3 d = p_ - x;
    const double r2 = dot(d, d);
    if (!(r2 > 0)) return std::nullopt;
    const double r = std::sqrt(r2);
    return LightSample{d / r, r, I_ / r2, 1};
  }
  double pdfLi(Vec3, Vec3) const override { return 0; }
  Color power() const override { return I_ * (4 * kPi); }
  std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng&) const override {
    return LightEmission{p_, sampleUniformSphere({u[0], u[1]}), I_ * (4 * kPi)};
  }

 private:
  Vec3 p_;
  Color I_;
};

class SpotLight final : public Light {
 public:
  SpotLight(Vec3 p, Vec3 axis, Color I, double outer, double inner)
      : p_(p),
        frame_(Frame::fromNormal(normalize(axis))),
        I_(I),
        cosOuter_(std::cos(outer)),
        cosInner_(std::cos(inner)) {}
  std::string kind() const override { return "spot"; }
  bool delta() const override { return true; }
  double falloff(Vec3 wLocal) const { return smoothstep(wLocal.z, cosOuter_, cosInner_); }
  std::optional<LightSample> sampleLi(Vec3 x, const Uniform3&) const override {
    const Vec3 d = p_ - x;
    const double r2 = dot(d, d);
    if (!(r2 > 0)) return std::nullopt;
    const double r = std::sqrt(r2);
    const double f = falloff(frame_.toLocal(-d / r));
    if (f == 0) return std::nullopt;
    return LightSample{d / r, r, I_ * (f / r2), 1};
  }
  double pdfLi(Vec3, Vec3) const override { return 0; }
  // 2 pi I [(1 - cos inner) + (cos inner - cos outer) / 2]: smoothstep integrates to 1/2.
  Color power() const override {
    return I_ * (2 * kPi * ((1 - cosInner_) + 0.5 * (cosInner_ - cosOuter_)));
  }
  std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng&) const override {
    const Vec3 w = sampleUniformCone({u[0], u[1]}, cosOuter_);
    const double pdf = uniformConePdf(w, cosOuter_);
    return LightEmission{p_, frame_.toWorld(w), I_ * (falloff(w) / pdf)};
  }

 private:
  Vec3 p_;
  Frame frame_;
  Color I_;
  double cosOuter_, cosInner_;
};

class AreaLight final : public Light {
 public:
  AreaLight(Vec3 c, Vec3 e1, Vec3 e2, Color L) : c_(c), e1_(e1), e2_(e2), L_(L) {
    const Vec3 n = cross(e1, e2);
    area_ = length(n);
    if (!(area_ > 0)) fail("area light: the edges must span a quad");
    n_ = n / area_;
  }
  std::string kind() const override { return "area"; }
  std::optional<LightSample> sampleLi(Vec3 x, const Uniform3& u) const override {
    const Vec3 p = c_ + e1_ * u[0] + e2_ * u[1];
    const Vec3 d = p - x;
    const double r2 = dot(d, d), r = std::sqrt(r2);
    if (!(r > 0)) return std::nullopt;
    const Vec3 wi = d / r;
    const double cosL = -dot(wi, n_);
    if (cosL <= 0) return std::nullopt;
    return LightSample{wi, r, L_, r2 / (area_ * cosL)};
  }
  double pdfLi(Vec3 x, Vec3 wi) const override {
    // Ray x + t wi against the quad.
    const double denom = dot(wi, n_);
    if (denom >= 0) return 0;
    const double t = dot(c_ - x, n_) / denom;
    if (!(t > 0)) return 0;
    const Vec3 p = x + wi * t - c_;
    const double a = dot(p, e1_) / dot(e1_, e1_), b = dot(p, e2_) / dot(e2_, e2_);
    if (a < 0 || a > 1 || b < 0 || b > 1) return 0;
    return t * t / (area_ * -denom);
  }
  Color surfaceLe(Vec3 normal, Vec3 d) const override {
    return dot(d, n_) < 0 && dot(normal, n_) != 0 ? L_ : Color();
  }
  Color power() const override { return L_ * (kPi * area_); }
  std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng&) const override {
    const Vec3 p = c_ + e1_ * u[0] + e2_ * u[1];
    const Vec3 w = Frame::fromNormal(n_).toWorld(sampleCosineHemisphere({u[2], u[3]}));
    return LightEmission{p, w, L_ * (kPi * area_)};
  }
  QuadGeometry quad() const { return {c_, e1_, e2_}; }

 private:
  Vec3 c_, e1_, e2_, n_;
  Color L_;
  double area_ = 0;
};

class IesLight final : public Light {
 public:
  IesLight(std::shared_ptr<const IesProfile> p, const Transform& t, double scale, Color tint)
      : profile_(std::move(p)), toWorld_(t), toLocal_(t.inverse()), scale_(scale), tint_(tint) {
    centre_ = toWorld_.point(profile_->centre());
  }
  std::string kind() const override { return "ies"; }
  bool delta() const override { return true; }
  double intensity(Vec3 wWorld) const {
    return scale_ * profile_->intensity(toLocal_.vector(wWorld));
  }
  std::optional<LightSample> sampleLi(Vec3 x, const Uniform3&) const override {
    const Vec3 d = centre_ - x;
    const double r2 = dot(d, d);
    if (!(r2 > 0)) return std::nullopt;
    const double r = std::sqrt(r2), I = intensity(-d / r);
    if (I <= 0) return std::nullopt;
    return LightSample{d / r, r, tint_ * (I / r2), 1};
  }
  double pdfLi(Vec3, Vec3) const override { return 0; }
  Color power() const override { return tint_ * (scale_ * profile_->totalFlux()); }
  std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng&) const override {
    const Vec3 w = sampleUniformSphere({u[0], u[1]});
    return LightEmission{centre_, w, tint_ * (intensity(w) * 4 * kPi)};
  }

 private:
  std::shared_ptr<const IesProfile> profile_;
  Transform toWorld_, toLocal_;
  Vec3 centre_;
  double scale_;
  Color tint_;
};

// A rectangle z = z0 of a luminaire frame, seen from its front (+z side).
struct Impostor {
  double x0, x1, y0, y1, z;
  // Local ray; t of the front hit.
  bool hit(Vec3 o, Vec3 d, double tmax, double& t) const {
    if (!(d.z < 0) || o.z <= z) return false;
    t = (z - o.z) / d.z;
    if (!(t > 0) || t >= tmax) return false;
    const double x = o.x + t * d.x, y = o.y + t * d.y;
    return x >= x0 && x <= x1 && y >= y0 && y <= y1;
  }
};

class LightFieldLight final : public Light {
 public:
  LightFieldLight(std::shared_ptr<const LightField> lf, std::shared_ptr<const EmissionSampler> s,
                  const Transform& t, double scale)
      : lf_(std::move(lf)),
        sampler_(std::move(s)),
        toWorld_(t),
        toLocal_(t.inverse()),
        scale_(scale) {
    const LightFieldGeometry& g = lf_->geometry();
    const auto [lo, hi] = lf_->basis().primal.support();
    box_ = {g.uView(0) + lo * g.du, g.uView(g.Nu - 1) + hi * g.du, g.vView(0) + lo * g.dv,
            g.vView(g.Nv - 1) + hi * g.dv, g.zS};
  }
  std::string kind() const override { return "lightfield"; }
  // The clamped reconstruction scaled onto the Eq. 10 flux (EmissionSampler::fluxScale: 1 without
  // negative coefficients), as the photons are: both integrators emit the measured flux.
  Color radiance(Vec3 pLocal, Vec3 wLocal) const {
    const auto L = lf_->radiance(pLocal, wLocal);
    const auto& k = sampler_->fluxScale();
    return Color{L[0] * k[0], L[1] * k[1], L[2] * k[2]} * scale_;
  }
  std::optional<LightSample> sampleLi(Vec3 x, const Uniform3& u) const override {
    const Vec3 xLocal = toLocal_.point(x);
    const EmissionSampler::PositionSample ps = sampler_->samplePositionTowards(xLocal, u);
    if (!(ps.pdfArea > 0)) return std::nullopt;
    const Vec3 pLocal(ps.u, ps.v, box_.z);
    const Vec3 d = xLocal - pLocal;
    const double r2 = dot(d, d), r = std::sqrt(r2);
    if (!(r > 0) || d.z <= 0) return std::nullopt;
    const Vec3 w = d / r;
    const Color L = radiance(pLocal, w);
    if (L.isBlack()) return std::nullopt;
    return LightSample{normalize(toWorld_.vector(-w)), r, L, ps.pdfArea * r2 / w.z};
  }
  double pdfLi(Vec3 x, Vec3 wi) const override {
    const Vec3 o = toLocal_.point(x), d = toLocal_.vector(wi);
    double t = 0;
    if (!box_.hit(o, d, 1e30, t)) return 0;
    const Vec3 p = o + d * t;
    const double pa = sampler_->positionPdfTowards(o, p.x, p.y);
    return pa * t * t / -d.z;
  }
  bool hitImpostor(const Ray& ray, double& t, Color& Le) const override {
    const Vec3 o = toLocal_.point(ray.o), d = toLocal_.vector(ray.d);
    if (!box_.hit(o, d, ray.tmax, t)) return false;
    Le = radiance(o + d * t, normalize(-d));
    return true;
  }
  Color power() const override { return Color(lf_->totalFlux()) * scale_; }
  std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng&) const override {
    return emission(sampler_->sample(u));
  }
  void sampleEmissions(std::span<const Uniform4> u, Rng&,
                       std::span<std::optional<LightEmission>> out) const override {
    LUXFIELD_CHECK(u.size() == out.size());
    thread_local std::vector<EmissionSample> emitted;
    emitted.resize(out.size());
    sampler_->sample(u, emitted);
    for (size_t i = 0; i < out.size(); ++i) out[i] = emission(emitted[i]);
  }
  std::optional<LightEmission> emission(const EmissionSample& e) const {
    if (!(e.pdf4 > 0)) return std::nullopt;
    return LightEmission{toWorld_.point(e.origin), normalize(toWorld_.vector(e.direction)),
                         Color(e.power) * scale_};
  }

 private:
  std::shared_ptr<const LightField> lf_;
  std::shared_ptr<const EmissionSampler> sampler_;
  Transform toWorld_, toLocal_;
  double scale_;
  Impostor box_{};
};

class LuminaireLight final : public Light {
 public:
  LuminaireLight(std::shared_ptr<const Luminaire> l, const Transform& t, double scale)
      : lum_(std::move(l)), toWorld_(t), toLocal_(t.inverse()), scale_(scale) {
    const ExitRegion e = lum_->exitRegion();
    box_ = {e.xMin, e.xMax, e.yMin, e.yMax, 0.0};
    area_ = (e.xMax - e.xMin) * (e.yMax - e.yMin);
  }
  std::string kind() const override { return "luminaire"; }
  Color radiance(Vec3 pLocal, Vec3 wLocal) const {
    return Color(lum_->radiance(pLocal, wLocal)) * scale_;
  }
  std::optional<LightSample> sampleLi(Vec3 x, const Uniform3& u) const override {
    const Vec3 p(box_.x0 + u[0] * (box_.x1 - box_.x0), box_.y0 + u[1] * (box_.y1 - box_.y0), 0);
    const Vec3 d = toLocal_.point(x) - p;
    const double r2 = dot(d, d), r = std::sqrt(r2);
    if (!(r > 0) || d.z <= 0) return std::nullopt;
    const Vec3 w = d / r;
    const Color L = radiance(p, w);
    if (L.isBlack()) return std::nullopt;
    return LightSample{normalize(toWorld_.vector(-w)), r, L, r2 / (area_ * w.z)};
  }
  double pdfLi(Vec3 x, Vec3 wi) const override {
    const Vec3 o = toLocal_.point(x), d = toLocal_.vector(wi);
    double t = 0;
    if (!box_.hit(o, d, 1e30, t)) return 0;
    return t * t / (area_ * -d.z);
  }
  bool hitImpostor(const Ray& ray, double& t, Color& Le) const override {
    const Vec3 o = toLocal_.point(ray.o), d = toLocal_.vector(ray.d);
    if (!box_.hit(o, d, ray.tmax, t)) return false;
    Le = radiance(o + d * t, normalize(-d));
    return true;
  }
  Color power() const override { return Color(lum_->totalFlux()) * scale_; }
  std::optional<LightEmission> sampleEmission(const Uniform4&, Rng& rng) const override {
    const std::optional<EmittedRay> e = lum_->sample(rng);
    if (!e) return std::nullopt;
    return LightEmission{toWorld_.point(e->origin), normalize(toWorld_.vector(e->direction)),
                         Color(e->power) * scale_};
  }

 private:
  std::shared_ptr<const Luminaire> lum_;
  Transform toWorld_, toLocal_;
  double scale_, area_ = 0;
  Impostor box_{};
};

class Tm25Light final : public Light {
 public:
  Tm25Light(std::shared_ptr<const RaySet> r, const Transform& t, double scale)
      : rays_(std::move(r)), toWorld_(t), scale_(scale) {
    if (rays_->size() == 0) fail("tm25 light: the ray file has no rays");
    total_ = rays_->totalFlux();
  }
  std::string kind() const override { return "tm25"; }
  bool pathTraceable() const override { return false; }
  std::optional<LightSample> sampleLi(Vec3, const Uniform3&) const override { return std::nullopt; }
  double pdfLi(Vec3, Vec3) const override { return 0; }
  Color power() const override { return Color(total_ * scale_); }
  // A ray chosen uniformly, carrying flux * N (its share times the count: the flux estimate).
  std::optional<LightEmission> sampleEmission(const Uniform4& u, Rng&) const override {
    const size_t n = rays_->size(),
                 i = std::min(n - 1, static_cast<size_t>(u[0] * static_cast<double>(n)));
    return LightEmission{toWorld_.point(rays_->position(i)),
                         normalize(toWorld_.vector(rays_->direction(i))),
                         Color(rays_->flux(i) * static_cast<double>(n) * scale_)};
  }

 private:
  std::shared_ptr<const RaySet> rays_;
  Transform toWorld_;
  double scale_, total_ = 0;
};

}  // namespace

void requireRigid(const Transform& t, const std::string& what) {
  const Vec3 x = t.vector({1, 0, 0}), y = t.vector({0, 1, 0}), z = t.vector({0, 0, 1});
  const double e = std::abs(length(x) - 1) + std::abs(length(y) - 1) + std::abs(length(z) - 1) +
                   std::abs(dot(x, y)) + std::abs(dot(y, z)) + std::abs(dot(x, z));
  if (e > 1e-6)
    fail("{}: the transform must be a rotation and translation (lights keep their size and units)",
         what);
}

std::unique_ptr<Light> makePointLight(Vec3 p, Color I) {
  return std::make_unique<PointLight>(p, I);
}
std::unique_ptr<Light> makeSpotLight(Vec3 p, Vec3 axis, Color I, double outer, double inner) {
  if (!(outer > 0 && outer < kPi) || !(inner >= 0 && inner <= outer))
    fail("spot light: need 0 <= inner <= outer < 180 deg");
  if (!(length(axis) > 0)) fail("spot light: the direction must not be zero");
  return std::make_unique<SpotLight>(p, axis, I, outer, inner);
}
std::unique_ptr<Light> makeAreaLight(Vec3 c, Vec3 e1, Vec3 e2, Color L) {
  return std::make_unique<AreaLight>(c, e1, e2, L);
}
std::unique_ptr<Light> makeIesLight(std::shared_ptr<const IesProfile> p, const Transform& t,
                                    double scale, Color tint) {
  requireRigid(t, "ies light");
  return std::make_unique<IesLight>(std::move(p), t, scale, tint);
}

std::unique_ptr<Light> makeFarFieldLight(const EmissionSampler& sampler, const Transform& t,
                                         double scale, uint64_t rays, uint64_t seed) {
  const auto flux = sampler.lightField().totalFlux();
  const double Y = luminance(flux[0], flux[1], flux[2]);
  if (!(Y > 0)) fail("far field: the light field emits no light");
  // Candela numbers equal to W/sr of the luminance (the scale's luminous flux is the Y flux in W),
  // coloured by the light field's mean colour: the point light emits the measured RGB flux.
  FarFieldSpec spec;
  spec.rays = rays;
  spec.seed = seed;
  spec.luminousFlux = Y;
  auto profile = std::make_shared<const IesProfile>(farFieldIes(sampler, spec));
  return makeIesLight(std::move(profile), t, scale, Color(flux[0] / Y, flux[1] / Y, flux[2] / Y));
}

std::unique_ptr<Light> makeFarFieldLight(const RaySet& rays, const Transform& t, double scale) {
  double forward = 0;  // the flux the far field keeps: rays into the +z hemisphere
  for (size_t i = 0; i < rays.size(); ++i)
    if (rays.direction(i).z > 0) forward += rays.flux(i);
  if (!(forward > 0)) fail("far field: the ray file sends no light into the +z hemisphere");
  FarFieldSpec spec;
  spec.luminousFlux = forward;
  return makeIesLight(std::make_shared<const IesProfile>(farFieldIesOfRays(rays, spec)), t, scale);
}
std::unique_ptr<Light> makeLightFieldLight(std::shared_ptr<const LightField> lf,
                                           std::shared_ptr<const EmissionSampler> s,
                                           const Transform& t, double scale) {
  requireRigid(t, "lightfield light");
  return std::make_unique<LightFieldLight>(std::move(lf), std::move(s), t, scale);
}
std::unique_ptr<Light> makeLuminaireLight(std::shared_ptr<const Luminaire> l, const Transform& t,
                                          double scale) {
  requireRigid(t, "luminaire light");
  return std::make_unique<LuminaireLight>(std::move(l), t, scale);
}
std::unique_ptr<Light> makeTm25Light(std::shared_ptr<const RaySet> r, const Transform& t,
                                     double scale) {
  requireRigid(t, "tm25 light");
  return std::make_unique<Tm25Light>(std::move(r), t, scale);
}

QuadGeometry areaLightQuad(const Light& light) {
  const auto* a = dynamic_cast<const AreaLight*>(&light);
  if (!a) fail("areaLightQuad: not an area light");
  return a->quad();
}

}  // namespace luxfield
