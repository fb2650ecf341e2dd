// Shared by the acquisition and capture tests: a luminaire whose radiance is a light field in
// the basis span (so a measurement of it has a known exact answer), and the relative L2 error.
#pragma once

#include <cmath>
#include <vector>

#include "luxfield/lightfield/lightfield.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield::testing {

// Test only: no forward sampler.
class SpanLuminaire final : public Luminaire {
 public:
  explicit SpanLuminaire(LightField lf) : lf_(std::move(lf)) {}
  std::string name() const override { return "span"; }
  nlohmann::json parameters() const override { return nlohmann::json::object(); }
  Color radiance(Vec3 o, Vec3 w) const override {
    if (!(w.z > 0)) return {0, 0, 0};
    return lf_.radianceUnclamped(toTwoPlane(lf_.geometry(), o, w), Reconstruction::Exact);
  }
  std::optional<EmittedRay> sample(Rng&) const override { return std::nullopt; }
  Color totalFlux() const override { return lf_.totalFlux(); }
  ExitRegion exitRegion() const override { return {-1, 1, -1, 1, 1}; }
  const LightField& lightField() const { return lf_; }

 private:
  LightField lf_;
};

// 5 x 5 views 2 mm apart, windows of 20 x 20 pixels of 0.5 mm moving 4 pixels per view, S 10 mm
// in front of the luminaire and M d behind S.
inline LightFieldGeometry smallGeometry(double d = 0.03) {
  LightFieldGeometry g;
  g.zS = 0.01;
  g.d = d;
  g.Nu = g.Nv = 5;
  g.du = g.dv = 2e-3;
  g.W = g.H = 20;
  g.ds = g.dt = 0.5e-3;
  g.sw = g.sh = 4;
  return g;
}

// ||a - b|| / ||b||.
inline double relativeL2(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    den += static_cast<double>(b[i]) * b[i];
  }
  return std::sqrt(num / den);
}

}  // namespace luxfield::testing
