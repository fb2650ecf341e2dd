#include "luxfield/render/material.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/optics.h"
#include "luxfield/util/warp.h"

namespace luxfield {

namespace {

Color textureLookup(const Image& t, Vec2 uv) {
  // Bilinear, repeating; v = 0 at the bottom of the image.
  const double x = (uv.x - std::floor(uv.x)) * t.width() - 0.5,
               y = (1 - (uv.y - std::floor(uv.y))) * t.height() - 0.5;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  Color c;
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int xi = ((x0 + dx) % t.width() + t.width()) % t.width(),
                yi = ((y0 + dy) % t.height() + t.height()) % t.height();
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      const float* p = t.pixel(xi, yi);
      c += (t.channels() >= 3 ? Color(p[0], p[1], p[2]) : Color(p[0])) * w;
    }
  return c;
}

class Diffuse final : public Material {
 public:
  Diffuse(Color a, std::shared_ptr<const Image> t) : albedo_(a), texture_(std::move(t)) {}
  Color albedo(Vec2 uv) const override {
    return texture_ ? albedo_ * textureLookup(*texture_, uv) : albedo_;
  }
  Color eval(Vec3 wo, Vec3 wi, Vec2 uv) const override {
    if (wo.z <= 0 || wi.z <= 0) return {};
    return albedo(uv) / kPi;
  }
  double pdf(Vec3 wo, Vec3 wi, Vec2) const override {
    return wo.z > 0 && wi.z > 0 ? wi.z / kPi : 0;
  }
  std::optional<BsdfSample> sample(Vec3 wo, Vec2 uv, double, Vec2 u2) const override {
    if (wo.z <= 0) return std::nullopt;
    const Vec3 wi = sampleCosineHemisphere(u2);
    if (wi.z <= 0) return std::nullopt;
    return BsdfSample{wi, albedo(uv) / kPi, wi.z / kPi, false};
  }
  std::string kind() const override { return "diffuse"; }

 private:
  Color albedo_;
  std::shared_ptr<const Image> texture_;
};

class Mirror final : public Material {
 public:
  explicit Mirror(Color r) : r_(r) {}
  Color eval(Vec3, Vec3, Vec2) const override { return {}; }
  double pdf(Vec3, Vec3, Vec2) const override { return 0; }
  std::optional<BsdfSample> sample(Vec3 wo, Vec2, double, Vec2) const override {
    if (wo.z <= 0) return std::nullopt;
    const Vec3 wi(-wo.x, -wo.y, wo.z);
    return BsdfSample{wi, r_ / wi.z, 1, true};
  }
  bool delta() const override { return true; }
  Color albedo(Vec2) const override { return {}; }
  std::string kind() const override { return "mirror"; }

 private:
  Color r_;
};

class Dielectric final : public Material {
 public:
  Dielectric(double eta, Color tint) : eta_(eta), tint_(tint) {}
  Color eval(Vec3, Vec3, Vec2) const override { return {}; }
  double pdf(Vec3, Vec3, Vec2) const override { return 0; }
  std::optional<BsdfSample> sample(Vec3 wo, Vec2, double u1, Vec2) const override {
    // Fresnel with eta = n_incident / n_transmitted (luminaire/optics.h); wo.z > 0 is outside.
    const double F = wo.z > 0 ? fresnelDielectric(wo.z, 1 / eta_) : fresnelDielectric(-wo.z, eta_);
    if (u1 < F) {
      const Vec3 wi(-wo.x, -wo.y, wo.z);
      return BsdfSample{wi, Color(F) / std::abs(wi.z), F, true};
    }
    // Refraction: eta relative to the side wo is on.
    const bool entering = wo.z > 0;
    const double eta = entering ? eta_ : 1 / eta_;
    const double cosI = std::abs(wo.z), sin2T = (1 - cosI * cosI) / (eta * eta);
    if (sin2T >= 1) return std::nullopt;  // total internal reflection has F = 1 above
    const double cosT = std::sqrt(1 - sin2T);
    const Vec3 wi = normalize(Vec3(-wo.x / eta, -wo.y / eta, entering ? -cosT : cosT));
    const double T = 1 - F;
    return BsdfSample{wi, tint_ * (T / (eta * eta)) / std::abs(wi.z), T, true};
  }
  bool delta() const override { return true; }
  bool twoSided() const override { return false; }
  double photonScale(Vec3 wo, Vec3 wi) const override {
    if (wo.z * wi.z >= 0) return 1;  // reflection
    return wo.z > 0 ? eta_ * eta_ : 1 / (eta_ * eta_);
  }
  Color albedo(Vec2) const override { return {}; }
  std::string kind() const override { return "dielectric"; }

 private:
  double eta_;
  Color tint_;
};

class Glossy final : public Material {
 public:
  Glossy(Color r0, double alpha) : r0_(r0), a_(alpha) {}
  double D(Vec3 h) const {
    const double c2 = h.z * h.z, t2 = (1 - c2) / c2, a2 = a_ * a_;
    const double x = a2 + t2;
    return a2 / (kPi * c2 * c2 * x * x);
  }
  double lambda(Vec3 w) const {
    const double c2 = w.z * w.z, t2 = (1 - c2) / c2;
    return 0.5 * (-1 + std::sqrt(1 + a_ * a_ * t2));
  }
  Color eval(Vec3 wo, Vec3 wi, Vec2) const override {
    if (wo.z <= 0 || wi.z <= 0) return {};
    const Vec3 h = normalize(wo + wi);
    const double G = 1 / (1 + lambda(wo) + lambda(wi));
    const double c = dot(wi, h), s = std::pow(1 - c, 5);
    const Color F = r0_ + (Color(1) - r0_) * s;
    return F * (D(h) * G / (4 * wo.z * wi.z));
  }
  double pdf(Vec3 wo, Vec3 wi, Vec2) const override {
    if (wo.z <= 0 || wi.z <= 0) return 0;
    const Vec3 h = normalize(wo + wi);
    return D(h) * h.z / (4 * dot(wo, h));
  }
  std::optional<BsdfSample> sample(Vec3 wo, Vec2 uv, double, Vec2 u2) const override {
    if (wo.z <= 0) return std::nullopt;
    // Normals by D(h) cos(theta_h): tan^2 theta = a^2 u / (1 - u).
    const double t2 = a_ * a_ * u2.x / (1 - u2.x), c = 1 / std::sqrt(1 + t2),
                 s = std::sqrt(std::max(0.0, 1 - c * c));
    const double phi = 2 * kPi * u2.y;
    const Vec3 h(s * std::cos(phi), s * std::sin(phi), c);
    const Vec3 wi = h * (2 * dot(wo, h)) - wo;
    if (wi.z <= 0) return std::nullopt;
    const double p = pdf(wo, wi, uv);
    if (!(p > 0)) return std::nullopt;
    return BsdfSample{wi, eval(wo, wi, uv), p, false};
  }
  Color albedo(Vec2) const override { return {}; }
  std::string kind() const override { return "glossy"; }

 private:
  Color r0_;
  double a_;
};

}  // namespace

std::unique_ptr<Material> makeDiffuse(Color albedo, std::shared_ptr<const Image> texture) {
  if (albedo.max() > 1 || albedo.r < 0 || albedo.g < 0 || albedo.b < 0)
    fail("diffuse: albedo must be within [0, 1]");
  return std::make_unique<Diffuse>(albedo, std::move(texture));
}
std::unique_ptr<Material> makeMirror(Color r) {
  if (r.max() > 1 || r.r < 0 || r.g < 0 || r.b < 0)
    fail("mirror: reflectance must be within [0, 1]");
  return std::make_unique<Mirror>(r);
}
std::unique_ptr<Material> makeDielectric(double eta, Color tint) {
  if (!(eta > 0)) fail("dielectric: eta must be positive");
  return std::make_unique<Dielectric>(eta, tint);
}
std::unique_ptr<Material> makeGlossy(Color r, double alpha) {
  if (!(alpha > 1e-4 && alpha <= 1)) fail("glossy: roughness must be in (1e-4, 1], got {}", alpha);
  if (r.max() > 1 || r.r < 0 || r.g < 0 || r.b < 0)
    fail("glossy: reflectance must be within [0, 1]");
  return std::make_unique<Glossy>(r, alpha);
}

}  // namespace luxfield
