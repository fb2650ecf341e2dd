// The slide projector of the luminaire issue, specified exactly so others can check it:
// an ideal thin lens of focal length f with a circular aperture of diameter D in the plane
// z = 0; a slide of width w (height w * rows / cols) centred on the axis at z = -a, where
// 1/a + 1/zf = 1/f for the focus distance zf; a uniform diffuse backlight of radiance Lb.
//
// Backwards: a ray leaving the lens at q with direction w crosses the image plane z = zf at
// p' = q + w zf / w_z and came from the slide point p = -(a / zf) p'_xy; its radiance is
// Lb T(p) (nearest slide pixel, T decoded from sRGB to linear), 0 outside the aperture or the
// slide. An ideal lens conserves radiance.
//
// Forwards: a slide point p with probability proportional to its transmittance and a uniform
// point q of the aperture define the ray, which leaves q towards the image point
// p' = (-(zf/a) p_xy, zf). The thin-lens mapping is paraxial, so it does not conserve etendue
// exactly off the axis; the radiance is *defined* by the backward trace above, and the forward
// sampler measures the same emission on the image side: the power is
// Lb T(p) G' / (pdf_p pdf_q) with G' = (zf/a)^2 cos^2 / |p' - q|^2 = (zf/a)^2 zf^2 / |p' - q|^4
// (the solid angle the image of the slide element subtends at q, times cos at q).
//
// Total flux: Lb * sum over slide pixels of T * (zf/a)^2 * the integral over the pixel of the
// point-to-disc form factor pi F(zf, (zf/a) rho, D/2) (closed form), 3 x 3 Gauss points per pixel.
#pragma once

#include "luxfield/image/image.h"
#include "luxfield/luminaire/luminaire.h"

namespace luxfield {

struct SlideProjectorParams {
  double focalLength = 0.059, aperture = 0.050, slideWidth = 0.036, focus = 1.0, radiance = 1.0;
  std::string slide;  // PNG path; empty: the built-in slide
};

class SlideProjector final : public Luminaire {
 public:
  SlideProjector(const SlideProjectorParams& p, Image slideLinear);

  std::string name() const override { return "slide-projector"; }
  nlohmann::json parameters() const override;
  Color radiance(Vec3 origin, Vec3 w) const override;
  std::optional<EmittedRay> sample(Rng& rng) const override;
  Color totalFlux() const override { return flux_; }
  ExitRegion exitRegion() const override;

  const SlideProjectorParams& params() const { return p_; }
  double slideDistance() const { return a_; }  // a
  double slideHeight() const { return h_; }
  const Image& slide() const { return slide_; }
  // The slide pixel a slide-plane point falls in, or false outside the slide.
  bool slidePixel(double px, double py, int& col, int& row) const;

 private:
  SlideProjectorParams p_;
  Image slide_;  // linear RGB transmittance
  double a_ = 0, h_ = 0;
  Color flux_{0, 0, 0};
  std::vector<double> cdf_;  // over slide pixels, by mean transmittance
  double totalWeight_ = 0;
};

// Point-to-parallel-disc: integral over a disc of radius R at distance h, seen from a point
// offset rho from its axis, of cos cos / r^2 dA  (= pi times the form factor).
double pointToDiscIntegral(double h, double rho, double R);

// The built-in slide: an inverted logo (white on black) with fine text, line pairs of several
// frequencies in both directions, flat grey areas and an asymmetric corner mark. Linear RGB.
Image builtinSlide();
// A PNG slide: 8 or 16 bit, decoded from sRGB to linear; grey gives equal RGB.
Image loadSlide(const std::string& path);

std::unique_ptr<Luminaire> makeSlideProjector(const nlohmann::json& params);

}  // namespace luxfield
