// Physical luminaire models with real (traced) optics; docs/LUMINAIRES.md describes each.
//  - maglite: a small spherical incandescent filament near the focus of a parabolic reflector
//    with a socket hole, behind a flat front glass (Fresnel). Moving the filament off the
//    focus (--focus-offset) opens the Mini Mag-Lite's dark central ring.
//  - led-flashlight: three small square LEDs in a triangle, each in its own parabolic cup and
//    displaced outwards from the cup's focus, so the three beams tilt inwards and overlap in a
//    roughly triangular, fairly uniform cone.
//  - bike-light: a 50 mm x 25 mm opening whose middle is opaque; its upper and lower edge strips
//    carry arrays of thin cylindrical lenslets (power in x only) in front of one LED, which
//    gives narrow vertical stripes whose near field changes strongly with distance.
#pragma once

#include "luxfield/luminaire/optics.h"

namespace luxfield {

// A luminaire whose optics are a ReflectorLamp.
class LampLuminaire final : public Luminaire {
 public:
  LampLuminaire(std::string name, nlohmann::json params, ReflectorLamp lamp);
  std::string name() const override { return name_; }
  nlohmann::json parameters() const override { return params_; }
  Color radiance(Vec3 origin, Vec3 w) const override { return lamp_.radiance(origin, w); }
  std::optional<EmittedRay> sample(Rng& rng) const override { return lamp_.sample(rng); }
  Color totalFlux() const override { return flux_; }
  ExitRegion exitRegion() const override;
  const ReflectorLamp& lamp() const { return lamp_; }

 private:
  std::string name_;
  nlohmann::json params_;
  ReflectorLamp lamp_;
  Color flux_;
};

class BikeLight final : public Luminaire {
 public:
  struct Params {
    double width = 0.05, height = 0.025, slot = 0.004;
    int lenslets = 10;
    double lensletFocal = 0.036, ledDistance = 0.040, ledRadius = 0.001, radiance = 1;
  };
  explicit BikeLight(const Params& p);
  std::string name() const override { return "bike-light"; }
  nlohmann::json parameters() const override;
  Color radiance(Vec3 origin, Vec3 w) const override;
  std::optional<EmittedRay> sample(Rng& rng) const override;
  Color totalFlux() const override { return flux_; }
  ExitRegion exitRegion() const override;

 private:
  bool lensletAt(double x, double y, double& centreX) const;
  Params p_;
  Color flux_;
};

std::unique_ptr<Luminaire> makeMaglite(const nlohmann::json& params);
std::unique_ptr<Luminaire> makeLedFlashlight(const nlohmann::json& params);
std::unique_ptr<Luminaire> makeBikeLight(const nlohmann::json& params);

}  // namespace luxfield
