#include "luxfield/luminaire/projector.h"

#include <algorithm>
#include <cmath>

#include "luxfield/image/canvas.h"
#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/quadrature.h"
#include "luxfield/util/warp.h"

namespace luxfield {

double pointToDiscIntegral(double h, double rho, double R) {
  // Form factor from a differential area to a parallel coaxial-offset disc:
  //   F = 1/2 [1 - (h^2 + rho^2 - R^2) / sqrt((h^2 + rho^2 + R^2)^2 - 4 R^2 rho^2)]
  const double a = h * h + rho * rho;
  const double root = std::sqrt((a + R * R) * (a + R * R) - 4 * R * R * rho * rho);
  return kPi * 0.5 * (1 - (a - R * R) / root);
}

SlideProjector::SlideProjector(const SlideProjectorParams& p, Image slide)
    : p_(p), slide_(std::move(slide)) {
  if (!(p_.focalLength > 0)) fail("slide-projector: focal length must be positive");
  if (!(p_.aperture > 0)) fail("slide-projector: aperture must be positive");
  if (!(p_.slideWidth > 0)) fail("slide-projector: slide width must be positive");
  if (!(p_.focus > p_.focalLength))
    fail("slide-projector: focus distance {} m must exceed the focal length {} m", p_.focus,
         p_.focalLength);
  if (!(p_.radiance >= 0) || !std::isfinite(p_.radiance))
    fail("slide-projector: radiance must be >= 0");
  if (slide_.channels() != 3 || slide_.empty())
    fail("slide-projector: the slide must be an RGB image");
  a_ = 1 / (1 / p_.focalLength - 1 / p_.focus);  // 1/a + 1/zf = 1/f
  h_ = p_.slideWidth * slide_.height() / slide_.width();

  // Flux and the pixel distribution for forward sampling.
  const int W = slide_.width(), H = slide_.height();
  const double pw = p_.slideWidth / W, ph = h_ / H;
  const QuadratureRule& g = gaussLegendre(3);
  const double magnification = p_.focus / a_, magnification2 = magnification * magnification;
  cdf_.assign(static_cast<size_t>(W) * H + 1, 0.0);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const float* t = slide_.pixel(c, r);
      const double x0 = -p_.slideWidth / 2 + c * pw, y1 = h_ / 2 - r * ph;
      double form = 0;  // mean over the pixel of the point-to-aperture integral
      for (size_t i = 0; i < 3; ++i)
        for (size_t j = 0; j < 3; ++j) {
          const double x = x0 + pw * 0.5 * (1 + g.nodes[i]), y = y1 - ph * 0.5 * (1 + g.nodes[j]);
          form += 0.25 * g.weights[i] * g.weights[j] * magnification2 *
                  pointToDiscIntegral(p_.focus, magnification * std::hypot(x, y), p_.aperture / 2);
        }
      for (int ch = 0; ch < 3; ++ch)
        flux_[static_cast<size_t>(ch)] += p_.radiance * t[ch] * form * pw * ph;
      const size_t k = static_cast<size_t>(r) * W + c;
      cdf_[k + 1] = cdf_[k] + (t[0] + t[1] + t[2]) / 3.0;
    }
  totalWeight_ = cdf_.back();
}

nlohmann::json SlideProjector::parameters() const {
  return {{"focal-length", p_.focalLength}, {"aperture", p_.aperture},
          {"slide-width", p_.slideWidth},   {"focus", p_.focus},
          {"radiance", p_.radiance},        {"slide", p_.slide.empty() ? "built-in" : p_.slide},
          {"slide-distance", a_},           {"slide-pixels", {slide_.width(), slide_.height()}}};
}

ExitRegion SlideProjector::exitRegion() const {
  const double R = p_.aperture / 2;
  // Steepest ray: from a slide corner through the opposite aperture edge.
  const double reach = std::hypot(p_.slideWidth / 2, h_ / 2) * p_.focus / a_ + R;
  return {-R, R, -R, R, std::atan(reach / p_.focus)};
}

bool SlideProjector::slidePixel(double px, double py, int& col, int& row) const {
  const double fx = (px + p_.slideWidth / 2) / p_.slideWidth, fy = (h_ / 2 - py) / h_;
  if (!(fx >= 0 && fx < 1 && fy >= 0 && fy < 1)) return false;
  col = std::min(slide_.width() - 1, static_cast<int>(fx * slide_.width()));
  row = std::min(slide_.height() - 1, static_cast<int>(fy * slide_.height()));
  return true;
}

Color SlideProjector::radiance(Vec3 o, Vec3 w) const {
  if (!(w.z > 0)) return {0, 0, 0};
  const Vec3 q = o - w * (o.z / w.z);  // on the lens plane z = 0
  const double R = p_.aperture / 2;
  if (q.x * q.x + q.y * q.y > R * R) return {0, 0, 0};
  // Through the ideal lens: the image-plane point and its conjugate on the slide.
  const double px = -(a_ / p_.focus) * (q.x + w.x * p_.focus / w.z);
  const double py = -(a_ / p_.focus) * (q.y + w.y * p_.focus / w.z);
  int c = 0, r = 0;
  if (!slidePixel(px, py, c, r)) return {0, 0, 0};
  const float* t = slide_.pixel(c, r);
  return {p_.radiance * t[0], p_.radiance * t[1], p_.radiance * t[2]};
}

std::optional<EmittedRay> SlideProjector::sample(Rng& rng) const {
  if (!(totalWeight_ > 0)) return std::nullopt;
  // 1. A slide pixel by transmittance, a uniform point in it.
  const double target = rng.uniform() * totalWeight_;
  const size_t k =
      static_cast<size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), target) - cdf_.begin()) - 1;
  const int W = slide_.width();
  const int c = static_cast<int>(k % static_cast<size_t>(W)),
            r = static_cast<int>(k / static_cast<size_t>(W));
  const double pw = p_.slideWidth / W, ph = h_ / slide_.height();
  const Vec3 p(-p_.slideWidth / 2 + (c + rng.uniform()) * pw, h_ / 2 - (r + rng.uniform()) * ph,
               -a_);
  const double pdfP = (cdf_[k + 1] - cdf_[k]) / totalWeight_ / (pw * ph);
  // 2. A uniform point on the aperture.
  const double R = p_.aperture / 2;
  const Vec2 disk = sampleUniformDisk({rng.uniform(), rng.uniform()});
  const Vec3 q(R * disk.x, R * disk.y, 0);
  const double pdfQ = uniformDiskPdf() / (R * R);
  // 3. The outgoing ray towards the image point p', with the image-side geometry (see header).
  const double m = p_.focus / a_;
  const Vec3 image(-m * p.x, -m * p.y, p_.focus);
  const Vec3 d = image - q;
  const double r2 = dot(d, d);
  const double G = m * m * p_.focus * p_.focus / (r2 * r2);
  const float* t = slide_.pixel(c, r);
  const double scale = p_.radiance * G / (pdfP * pdfQ);
  return EmittedRay{
      q, normalize(image - q), {scale * t[0], scale * t[1], scale * t[2]}, pdfP * pdfQ};
}

Image builtinSlide() {
  // 480 x 320 pixels (36 x 24 mm at the default width: 75 um pixels). Drawn white on black.
  constexpr int W = 480, H = 320;
  Canvas cv(W, H, 0.0);
  cv.text(24, 92, 78, "luxfield", 1.0, true);
  cv.text(26, 122, 15, "Accurate Light Source Acquisition and Rendering", 1.0);
  cv.text(26, 138, 9, "Goesele, Granier, Heidrich, Seidel - SIGGRAPH 2003 - near-field photometry",
          0.9);
  // Line pairs: periods 16, 8, 4, 2 pixels, vertical bars then horizontal bars.
  double x = 24;
  for (int period : {16, 8, 4, 2}) {
    for (int i = 0; i < 48 / period; ++i) cv.fillRect(x + i * period, 160, period / 2.0, 60, 1.0);
    x += 56;
  }
  double y = 160;
  for (int period : {16, 8, 4}) {
    for (int i = 0; i < 36 / period; ++i) cv.fillRect(260, y + i * period, 60, period / 2.0, 1.0);
    y += 40;
  }
  // Flat grey areas.
  cv.fillRect(24, 240, 60, 56, 0.25);
  cv.fillRect(92, 240, 60, 56, 0.5);
  cv.fillRect(160, 240, 60, 56, 0.75);
  cv.fillRect(228, 240, 60, 56, 1.0);
  // A ring and a disc, and an asymmetric corner mark (an L at the top left).
  cv.strokeCircle(400, 230, 50, 3, 1.0);
  cv.fillCircle(400, 230, 20, 0.6);
  cv.fillRect(4, 4, 36, 6, 1.0);
  cv.fillRect(4, 4, 6, 24, 1.0);
  const Image grey = cv.toImage();
  Image rgb(W, H, 3);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c)
      for (int ch = 0; ch < 3; ++ch) rgb.at(c, r, ch) = grey.at(c, r);
  return rgb;
}

Image loadSlide(const std::string& path) {
  if (lowerExtension(path) != ".png") fail("{}: the slide must be a PNG (8 or 16 bit)", path);
  const Image img = readPng(path);
  Image rgb(img.width(), img.height(), 3);
  for (int r = 0; r < img.height(); ++r)
    for (int c = 0; c < img.width(); ++c)
      for (int ch = 0; ch < 3; ++ch) {
        const int src = img.channels() >= 3 ? ch : 0;  // grey gives equal RGB; alpha ignored
        rgb.at(c, r, ch) = static_cast<float>(srgbToLinear(img.at(c, r, src)));
      }
  return rgb;
}

std::unique_ptr<Luminaire> makeSlideProjector(const nlohmann::json& params) {
  Params p("slide-projector", params);
  SlideProjectorParams s;
  s.focalLength = p.length("focal-length", s.focalLength);
  s.aperture = p.length("aperture", s.aperture);
  s.slideWidth = p.length("slide-width", s.slideWidth);
  s.focus = p.length("focus", s.focus);
  s.radiance = p.number("radiance", s.radiance);
  s.slide = p.text("slide", "");
  p.finish();
  return std::make_unique<SlideProjector>(s, s.slide.empty() ? builtinSlide() : loadSlide(s.slide));
}

}  // namespace luxfield
