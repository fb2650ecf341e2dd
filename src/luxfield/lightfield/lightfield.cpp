#include "luxfield/lightfield/lightfield.h"

#include <cmath>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {

constexpr EnumNames<Reconstruction, 2> kReconstructionNames{
    "reconstruction method",
    {{{Reconstruction::Exact, "exact"}, {Reconstruction::Approximate, "approx"}}}};
std::string toString(Reconstruction r) { return kReconstructionNames.name(r); }
Reconstruction parseReconstruction(const std::string& s) { return kReconstructionNames.parse(s); }

constexpr EnumNames<Coefficients, 2> kCoefficientsNames{
    "coefficients",
    {{{Coefficients::Measured, "measured"}, {Coefficients::NonNegative, "nonnegative"}}}};
std::string toString(Coefficients c) { return kCoefficientsNames.name(c); }
Coefficients parseCoefficients(const std::string& s) { return kCoefficientsNames.parse(s); }

constexpr EnumNames<FieldReconstruction, 3> kFieldReconstructionNames{
    "reconstruction",
    {{{FieldReconstruction::NonNegative, "nonnegative"},
      {FieldReconstruction::Clamped, "clamped"},
      {FieldReconstruction::Signed, "signed"}}}};
std::string toString(FieldReconstruction r) { return kFieldReconstructionNames.name(r); }
FieldReconstruction parseFieldReconstruction(const std::string& s) {
  return kFieldReconstructionNames.parse(s);
}

constexpr EnumNames<Prefilter, 3> kPrefilterNames{
    "prefilter",
    {{{Prefilter::Dual, "dual"}, {Prefilter::Box, "box"}, {Prefilter::Pinhole, "pinhole"}}}};
std::string toString(Prefilter p) { return kPrefilterNames.name(p); }
Prefilter parsePrefilter(const std::string& s) { return kPrefilterNames.parse(s); }

LightField::LightField(LightFieldGeometry g, LightFieldInfo info, const std::vector<float>& views,
                       StorageKind storage)
    : g_(g), info_(std::move(info)), basis_(makeBasisPair(info_.basis, info_.dualSpec)) {
  g_.validate();
  const size_t expected = g_.viewCount() * g_.pixelsPerView() * 3;
  if (views.size() != expected)
    fail("light field: {} values given, the geometry needs {}", views.size(), expected);
  if (!std::isfinite(info_.absoluteScale) || !(info_.absoluteScale > 0))
    fail("light field: absolute scale must be positive, got {}", info_.absoluteScale);
  store_ = PixelStore(views, storage);
}

Color LightField::radianceUnclamped(const TwoPlaneRay& r, Reconstruction method) const {
  const auto [lo, hi] = basis_.primal.support();
  const PiecewisePolynomial& phi = basis_.primal.function();
  // Grid coordinates on S: view m sits at gu = m.
  const double gu = (r.u - g_.uView(0)) / g_.du, gv = (r.v - g_.vView(0)) / g_.dv;
  const int m0 = std::max(0, static_cast<int>(std::ceil(gu - hi))),
            m1 = std::min(g_.Nu - 1, static_cast<int>(std::floor(gu - lo)));
  const int n0 = std::max(0, static_cast<int>(std::ceil(gv - hi))),
            n1 = std::min(g_.Nv - 1, static_cast<int>(std::floor(gv - lo)));
  Color sum{0, 0, 0};
  if (m0 > m1 || n0 > n1) return sum;
  // Global M pixel of (s, t).
  const double fs = (r.s - g_.s0()) / g_.ds, ft = (r.t - g_.t0()) / g_.dt;
  if (!(fs >= 0) || !(ft >= 0) || fs >= g_.globalWidth() || ft >= g_.globalHeight()) return sum;
  const int K = static_cast<int>(fs), J = static_cast<int>(ft);
  const double d2 = g_.d * g_.d;
  for (int n = n0; n <= n1; ++n) {
    const double wv = phi(gv - n);
    const int j = J - g_.offsetT(n);
    if (wv == 0 || j < 0 || j >= g_.H) continue;
    for (int m = m0; m <= m1; ++m) {
      const double wu = phi(gu - m);
      const int k = K - g_.offsetS(m);
      if (wu == 0 || k < 0 || k >= g_.W) continue;
      double w = wu * wv;
      if (method == Reconstruction::Approximate) {
        // Eq. 13-15: the geometric term at the view's filter centre and the pixel's centre,
        // divided out of the measurement (box filter on M: a per-pixel division).
        const double sc = g_.s0() + (K + 0.5) * g_.ds, tc = g_.t0() + (J + 0.5) * g_.dt;
        const double dx = sc - g_.uView(m), dy = tc - g_.vView(n);
        const double Rc2 = dx * dx + dy * dy + d2;
        w *= Rc2 * Rc2 / d2;
      }
      const Color e = E(m, n, k, j);
      sum[0] += w * e.r;
      sum[1] += w * e.g;
      sum[2] += w * e.b;
    }
  }
  double factor = 1.0 / (g_.du * g_.dv);
  if (method == Reconstruction::Exact) {
    // Eq. 8: R^2 / cos^2 = R^4 / d^2 for the ray itself.
    const double dx = r.s - r.u, dy = r.t - r.v;
    const double R2 = dx * dx + dy * dy + d2;
    factor *= R2 * R2 / d2;
  }
  return sum * factor;
}

Color LightField::radiance(const TwoPlaneRay& r, Reconstruction method) const {
  return radianceUnclamped(r, method).positivePart();
}

Color LightField::radiance(Vec3 o, Vec3 w, Reconstruction method) const {
  if (!(w.z > 0)) return {0, 0, 0};
  return radiance(toTwoPlane(g_, o, w), method);
}

Color LightField::totalFlux() const {
  Color sum{0, 0, 0};
  const size_t n = store_.size();
  for (size_t i = 0; i < n; ++i) {
    const Color e = store_.get(i);
    sum[0] += e.r;
    sum[1] += e.g;
    sum[2] += e.b;
  }
  const double basisIntegral = basis_.primal.integral();
  return sum * (g_.ds * g_.dt * basisIntegral * basisIntegral);
}

}  // namespace luxfield
