#include "luxfield/luminaire/flashlights.h"

#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/warp.h"

namespace luxfield {
namespace {
constexpr int64_t kFluxSamples = 4'000'000;
constexpr uint64_t kFluxSeed = 0x5eed;
const Color kWarmWhite{1.0, 0.70, 0.40};  // incandescent, linear RGB
const Color kCoolWhite{0.92, 1.0, 1.08};  // phosphor LED

Color scaled(const Color& s, double k) { return {s[0] * k, s[1] * k, s[2] * k}; }

void requirePositive(const char* lum, const char* key, double v) {
  if (!(v > 0) || !std::isfinite(v)) fail("luminaire {}: {} must be positive, got {}", lum, key, v);
}
}  // namespace

LampLuminaire::LampLuminaire(std::string name, nlohmann::json params, ReflectorLamp lamp)
    : name_(std::move(name)),
      params_(std::move(params)),
      lamp_(std::move(lamp)),
      flux_(lamp_.estimateFlux(kFluxSamples, kFluxSeed)) {}

ExitRegion LampLuminaire::exitRegion() const {
  const double R = lamp_.glassRadius;
  return {-R, R, -R, R, lamp_.maxExitAngle()};
}

std::unique_ptr<Luminaire> makeMaglite(const nlohmann::json& params) {
  Params p("maglite", params);
  const double focal = p.length("reflector-focal-length", 0.003);
  const double rim = p.length("reflector-radius", 0.011);
  const double hole = p.length("socket-radius", 0.0025);
  const double filament = p.length("filament-radius", 0.0004);
  const double offset = p.length("focus-offset", 0.0008);
  const double glass = p.length("glass-thickness", 0.0015);
  const double reflectance = p.number("reflectance", 0.88);
  const double L = p.number("radiance", 1.0);
  p.finish();
  for (auto [k, v] : {std::pair{"reflector-focal-length", focal},
                      {"reflector-radius", rim},
                      {"filament-radius", filament},
                      {"glass-thickness", glass}})
    requirePositive("maglite", k, v);
  if (hole < 0 || hole >= rim)
    fail("luminaire maglite: socket-radius must be in [0, reflector-radius)");
  if (reflectance < 0 || reflectance > 1) fail("luminaire maglite: reflectance must be in [0, 1]");
  ReflectorLamp lamp;
  lamp.glassThickness = glass;
  lamp.glassRadius = rim;
  lamp.rimZ = -glass - 0.0005;
  const double vertexZ = lamp.rimZ - rim * rim / (4 * focal);
  lamp.cups.push_back({{0, 0, vertexZ}, {0, 0, 1}, focal, hole, rim, reflectance});
  const double filamentZ = vertexZ + focal + offset;
  if (filamentZ + filament >= -glass)
    fail("luminaire maglite: the filament would touch the glass (focus-offset too large)");
  if (filamentZ - filament <= vertexZ)
    fail("luminaire maglite: the filament would sit behind the reflector");
  lamp.spheres.push_back({{0, 0, filamentZ}, filament, scaled(kWarmWhite, L)});
  nlohmann::json j = {{"reflector-focal-length", focal}, {"reflector-radius", rim},
                      {"socket-radius", hole},           {"filament-radius", filament},
                      {"focus-offset", offset},          {"glass-thickness", glass},
                      {"reflectance", reflectance},      {"radiance", L},
                      {"filament-z", filamentZ},         {"vertex-z", vertexZ}};
  return std::make_unique<LampLuminaire>("maglite", j, std::move(lamp));
}

std::unique_ptr<Luminaire> makeLedFlashlight(const nlohmann::json& params) {
  Params p("led-flashlight", params);
  const double ring = p.length("led-ring-radius", 0.0065);
  const double focal = p.length("cup-focal-length", 0.0012);
  const double rim = p.length("cup-radius", 0.0055);
  const double led = p.length("led-size", 0.0009);
  const double tilt = p.number("cup-tilt-degrees", 4.0) * kPi / 180;
  const double glassR = p.length("glass-radius", 0.012);
  const double glass = p.length("glass-thickness", 0.002);
  const double reflectance = p.number("reflectance", 0.9);
  const double L = p.number("radiance", 1.0);
  p.finish();
  for (auto [k, v] : {std::pair{"led-ring-radius", ring},
                      {"cup-focal-length", focal},
                      {"cup-radius", rim},
                      {"led-size", led},
                      {"glass-radius", glassR},
                      {"glass-thickness", glass}})
    requirePositive("led-flashlight", k, v);
  if (ring + rim > glassR) fail("luminaire led-flashlight: the cups do not fit under the glass");
  ReflectorLamp lamp;
  lamp.glassThickness = glass;
  lamp.glassRadius = glassR;
  lamp.rimZ = -glass - 0.0005;
  for (int i = 0; i < 3; ++i) {
    // Each cup is tilted outwards by `tilt`; its LED sits at the cup's focus, facing along it.
    const double a = kPi / 2 + i * 2 * kPi / 3;
    const Vec3 out(std::cos(a), std::sin(a), 0);
    const Vec3 axis = normalize(Vec3(0, 0, 1) * std::cos(tilt) + out * std::sin(tilt));
    const Vec3 rimCentre(ring * out.x, ring * out.y, lamp.rimZ);
    const double depth = rim * rim / (4 * focal);
    const Vec3 vertex = rimCentre - axis * depth;
    lamp.cups.push_back({vertex, axis, focal, 0.6 * led, rim, reflectance});
    lamp.squares.push_back({vertex + axis * focal, axis, led / 2, scaled(kCoolWhite, L)});
  }
  nlohmann::json j = {{"led-ring-radius", ring},
                      {"cup-focal-length", focal},
                      {"cup-radius", rim},
                      {"led-size", led},
                      {"cup-tilt-degrees", tilt * 180 / kPi},
                      {"glass-radius", glassR},
                      {"glass-thickness", glass},
                      {"reflectance", reflectance},
                      {"radiance", L}};
  return std::make_unique<LampLuminaire>("led-flashlight", j, std::move(lamp));
}

BikeLight::BikeLight(const Params& p) : p_(p) {
  for (auto [k, v] : {std::pair{"width", p.width},
                      {"height", p.height},
                      {"slot", p.slot},
                      {"lenslet-focal-length", p.lensletFocal},
                      {"led-distance", p.ledDistance},
                      {"led-radius", p.ledRadius}})
    requirePositive("bike-light", k, v);
  if (p.lenslets < 1 || p.lenslets > 1000)
    fail("luminaire bike-light: lenslets must be in [1, 1000]");
  if (2 * p.slot > p.height)
    fail("luminaire bike-light: two slots of {} m do not fit in the height", p.slot);
  // Flux by forward sampling: every sample has a valid path, so this converges quickly.
  flux_ = meanSampledPower([this](Rng& rng) { return sample(rng); }, int64_t{1} << 21, kFluxSeed);
}

nlohmann::json BikeLight::parameters() const {
  return {{"width", p_.width},
          {"height", p_.height},
          {"slot", p_.slot},
          {"lenslets", p_.lenslets},
          {"lenslet-focal-length", p_.lensletFocal},
          {"led-distance", p_.ledDistance},
          {"led-radius", p_.ledRadius},
          {"radiance", p_.radiance}};
}

bool BikeLight::lensletAt(double x, double y, double& centreX) const {
  if (std::abs(x) >= p_.width / 2 || std::abs(y) > p_.height / 2 ||
      std::abs(y) < p_.height / 2 - p_.slot)
    return false;
  const double pitch = p_.width / p_.lenslets;
  const int k = std::min(p_.lenslets - 1, static_cast<int>((x + p_.width / 2) / pitch));
  centreX = -p_.width / 2 + (k + 0.5) * pitch;
  return true;
}

Color BikeLight::radiance(Vec3 o, Vec3 w) const {
  if (!(w.z > 0)) return {0, 0, 0};
  const Vec3 q = o - w * (o.z / w.z);
  double xc = 0;
  if (!lensletAt(q.x, q.y, xc)) return {0, 0, 0};
  // Thin cylindrical lenslet (power in x): the slope in x changed by -(x - xc) / f on the way
  // out, so the incoming ray had slope sx + (x - xc) / f. Back to the LED plane z = -h.
  const double sx = w.x / w.z + (q.x - xc) / p_.lensletFocal, sy = w.y / w.z;
  const double px = q.x - p_.ledDistance * sx, py = q.y - p_.ledDistance * sy;
  if (px * px + py * py > p_.ledRadius * p_.ledRadius) return {0, 0, 0};
  return scaled(kCoolWhite, p_.radiance);
}

std::optional<EmittedRay> BikeLight::sample(Rng& rng) const {
  // 1. A uniform point of the LED disc and of the two slots.
  const Vec2 disk = sampleUniformDisk({rng.uniform(), rng.uniform()});
  const double px = p_.ledRadius * disk.x, py = p_.ledRadius * disk.y;
  const double qx = (rng.uniform() - 0.5) * p_.width;
  const double band = p_.height / 2 - p_.slot * rng.uniform();
  const double qy = rng.uniform() < 0.5 ? band : -band;
  double xc = 0;
  if (!lensletAt(qx, qy, xc)) return std::nullopt;  // measure-zero edge
  const double pdf = 1 / (kPi * p_.ledRadius * p_.ledRadius) / (2 * p_.slot * p_.width);
  // 2. The lenslet bends the slope in x; the outgoing direction.
  const double sx = (qx - px) / p_.ledDistance - (qx - xc) / p_.lensletFocal,
               sy = (qy - py) / p_.ledDistance;
  const Vec3 w = normalize(Vec3(sx, sy, 1));
  // 3. Power: cos dOmega_out dA_q = cos^4(theta_out) / h^2 dA_led dA_q (the slopes move with the
  //    LED point at rate 1/h in both axes), so the radiance of the backward trace is honoured.
  const double c4 = w.z * w.z * w.z * w.z;
  const double k = c4 / (p_.ledDistance * p_.ledDistance) / pdf;
  const Color L = scaled(kCoolWhite, p_.radiance);
  return EmittedRay{{qx, qy, 0}, w, {L[0] * k, L[1] * k, L[2] * k}, pdf};
}

ExitRegion BikeLight::exitRegion() const {
  const double sx = (p_.width / 2 + p_.ledRadius) / p_.ledDistance +
                    0.5 * p_.width / p_.lenslets / p_.lensletFocal;
  const double sy = (p_.height / 2 + p_.ledRadius) / p_.ledDistance;
  return {-p_.width / 2, p_.width / 2, -p_.height / 2, p_.height / 2,
          std::atan(std::hypot(sx, sy))};
}

std::unique_ptr<Luminaire> makeBikeLight(const nlohmann::json& params) {
  luxfield::Params p("bike-light", params);
  BikeLight::Params b;
  b.width = p.length("width", b.width);
  b.height = p.length("height", b.height);
  b.slot = p.length("slot", b.slot);
  b.lenslets = static_cast<int>(p.number("lenslets", b.lenslets));
  b.lensletFocal = p.length("lenslet-focal-length", b.lensletFocal);
  b.ledDistance = p.length("led-distance", b.ledDistance);
  b.ledRadius = p.length("led-radius", b.ledRadius);
  b.radiance = p.number("radiance", b.radiance);
  p.finish();
  return std::make_unique<BikeLight>(b);
}

}  // namespace luxfield
