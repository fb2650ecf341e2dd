#include "luxfield/lightfield/synthetic.h"

#include <cmath>

#include "luxfield/util/parallel.h"

namespace luxfield {

LightField makeSpanLightField(const LightFieldGeometry& g, const LightFieldInfo& info,
                              const CoefficientFunction& l, StorageKind storage) {
  g.validate();
  std::vector<float> views(g.viewCount() * g.pixelsPerView() * 3);
  const double area = g.du * g.dv;
  parallelFor(0, g.Nv, [&](int64_t n64) {
    const int n = static_cast<int>(n64);
    for (int m = 0; m < g.Nu; ++m)
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) {
          const double s = g.s0() + (g.offsetS(m) + k + 0.5) * g.ds;
          const double t = g.t0() + (g.offsetT(n) + j + 0.5) * g.dt;
          const Color c = l(g.uView(m), g.vView(n), s, t);
          const size_t i =
              (((static_cast<size_t>(n) * static_cast<size_t>(g.Nu) + static_cast<size_t>(m)) *
                    static_cast<size_t>(g.H) +
                static_cast<size_t>(j)) *
                   static_cast<size_t>(g.W) +
               static_cast<size_t>(k)) *
              3;
          views[i] = static_cast<float>(area * c.r);
          views[i + 1] = static_cast<float>(area * c.g);
          views[i + 2] = static_cast<float>(area * c.b);
        }
  });
  return LightField(g, info, views, storage);
}

CoefficientFunction beamCoefficients(double apertureRadius, double spread, double d, double tiltX,
                                     double tiltY) {
  return [=](double u, double v, double s, double t) {
    const double r2 = u * u + v * v;
    if (r2 > apertureRadius * apertureRadius) return Color{};
    const double ax = std::atan2(s - u, d) - tiltX, ay = std::atan2(t - v, d) - tiltY;
    // Radiance L = R^4 / d^2 l (Eq. 6 at the view and pixel centres): l = L d^2 / R^4.
    const double R2 = (s - u) * (s - u) + (t - v) * (t - v) + d * d;
    const double L = std::exp(-0.5 * (ax * ax + ay * ay) / (spread * spread));
    const auto value = static_cast<float>(L * d * d / (R2 * R2));
    return Color{value, value, value};
  };
}

}  // namespace luxfield
