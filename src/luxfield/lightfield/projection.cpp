#include "luxfield/lightfield/projection.h"

#include <algorithm>
#include <cmath>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {
namespace {

// Weights of one axis: for output pixel X and view m, w[k - k0] = A[X, m, k] for the window
// pixels k it reaches.
struct AxisWeights {
  int k0 = 0;
  std::vector<double> w;
};

struct AxisSetup {
  int res;                   // output pixels
  double lo, pitch;          // output pixel X covers [lo + X pitch, lo + (X + 1) pitch]
  int views;                 // Nu
  double spacing;            // du
  double view0;              // u_0
  int window;                // W
  double m0, mPitch;         // global M grid origin and pitch
  double alpha;              // D / d
  std::vector<int> offsets;  // window offset of each view
};

// A[X, m, k] = 1 / (pitch du) * integral over u and x in pixel X of phi_m(u) [s(u, x) in pixel k],
// with s = (x + (alpha - 1) u) / alpha.
std::vector<std::vector<AxisWeights>> axisWeights(const AxisSetup& a,
                                                  const PiecewisePolynomial& phi) {
  const double plo = phi.support().first, phi1 = phi.support().second;
  const double beta = a.alpha - 1;
  const int points = phi.degree() / 2 + 2;
  std::vector<std::vector<AxisWeights>> out(static_cast<size_t>(a.res),
                                            std::vector<AxisWeights>(static_cast<size_t>(a.views)));
  parallelFor(0, a.res, [&](int64_t X) {
    const double xa = a.lo + static_cast<double>(X) * a.pitch, xb = xa + a.pitch;
    for (int m = 0; m < a.views; ++m) {
      const double um = a.view0 + m * a.spacing;
      const double ua = um + plo * a.spacing, ub = um + phi1 * a.spacing;
      // s over the corners of [ua, ub] x [xa, xb]
      double smin = 1e300, smax = -1e300;
      for (double u : {ua, ub})
        for (double x : {xa, xb}) {
          const double s = (x + beta * u) / a.alpha;
          smin = std::min(smin, s);
          smax = std::max(smax, s);
        }
      const int off = a.offsets[static_cast<size_t>(m)];
      const int K0 = std::max(off, static_cast<int>(std::floor((smin - a.m0) / a.mPitch)));
      const int K1 =
          std::min(off + a.window - 1, static_cast<int>(std::floor((smax - a.m0) / a.mPitch)));
      if (K0 > K1) continue;
      AxisWeights& aw = out[static_cast<size_t>(X)][static_cast<size_t>(m)];
      aw.k0 = K0 - off;
      aw.w.assign(static_cast<size_t>(K1 - K0 + 1), 0.0);
      std::vector<double> br;
      for (double b : phi.breaks()) br.push_back(um + b * a.spacing);
      for (int K = K0; K <= K1; ++K) {
        const double sK = a.m0 + K * a.mPitch;
        const double c1 = std::min(a.alpha * sK, a.alpha * (sK + a.mPitch));
        const double c2 = std::max(a.alpha * sK, a.alpha * (sK + a.mPitch));
        auto overlap = [&](double u) {
          return std::max(0.0, std::min(xb, c2 - beta * u) - std::max(xa, c1 - beta * u));
        };
        // The integrand is a polynomial between phi's breakpoints and the overlap's kinks.
        std::vector<double> cuts = br;
        if (beta != 0)
          for (double c : {c1 - xa, c1 - xb, c2 - xa, c2 - xb}) cuts.push_back(c / beta);
        const double sum = integratePiecewise(
            [&](double u) { return phi((u - um) / a.spacing) * overlap(u); }, ua, ub, cuts, points);
        aw.w[static_cast<size_t>(K - K0)] = sum / (a.pitch * a.spacing);
      }
    }
  });
  return out;
}

Image projectExact(const LightField& lf, const ProjectionSpec& p, double D) {
  const LightFieldGeometry& g = lf.geometry();
  const PiecewisePolynomial& phi = lf.basis().primal.function();
  AxisSetup ax{p.resX,
               p.centre.x - 0.5 * p.width,
               p.width / p.resX,
               g.Nu,
               g.du,
               g.uView(0),
               g.W,
               g.s0(),
               g.ds,
               D / g.d,
               {}};
  AxisSetup ay{p.resY,
               p.centre.y - 0.5 * p.height,
               p.height / p.resY,
               g.Nv,
               g.dv,
               g.vView(0),
               g.H,
               g.t0(),
               g.dt,
               D / g.d,
               {}};
  for (int m = 0; m < g.Nu; ++m) ax.offsets.push_back(g.offsetS(m));
  for (int n = 0; n < g.Nv; ++n) ay.offsets.push_back(g.offsetT(n));
  const auto A = axisWeights(ax, phi), B = axisWeights(ay, phi);
  const std::vector<float> E = lf.viewData();
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H),
               Nu = static_cast<size_t>(g.Nu);

  Image out(p.resX, p.resY, 3);
  const double scale = g.d * g.d / (D * D);
  Progress progress("project", p.resX);
  parallelFor(0, p.resX, [&](int64_t X) {
    // F[n][j][c] = sum_m sum_k A[X, m, k] E_mn[k, j, c]
    std::vector<double> F(static_cast<size_t>(g.Nv) * H * 3, 0.0);
    for (int n = 0; n < g.Nv; ++n)
      for (int m = 0; m < g.Nu; ++m) {
        const AxisWeights& a = A[static_cast<size_t>(X)][static_cast<size_t>(m)];
        if (a.w.empty()) continue;
        const float* view =
            &E[((static_cast<size_t>(n) * Nu + static_cast<size_t>(m)) * H) * W * 3];
        double* f = &F[static_cast<size_t>(n) * H * 3];
        for (size_t j = 0; j < H; ++j) {
          const float* row = view + (j * W + static_cast<size_t>(a.k0)) * 3;
          double r = 0, gg = 0, b = 0;
          for (size_t i = 0; i < a.w.size(); ++i) {
            r += a.w[i] * row[3 * i];
            gg += a.w[i] * row[3 * i + 1];
            b += a.w[i] * row[3 * i + 2];
          }
          f[3 * j] += r;
          f[3 * j + 1] += gg;
          f[3 * j + 2] += b;
        }
      }
    for (int Y = 0; Y < p.resY; ++Y) {
      double sum[3] = {0, 0, 0};
      for (int n = 0; n < g.Nv; ++n) {
        const AxisWeights& bw = B[static_cast<size_t>(Y)][static_cast<size_t>(n)];
        const double* f = &F[(static_cast<size_t>(n) * H + static_cast<size_t>(bw.k0)) * 3];
        for (size_t i = 0; i < bw.w.size(); ++i)
          for (int c = 0; c < 3; ++c) sum[c] += bw.w[i] * f[3 * i + static_cast<size_t>(c)];
      }
      for (int c = 0; c < 3; ++c)
        out.at(static_cast<int>(X), p.resY - 1 - Y, c) = static_cast<float>(scale * sum[c]);
    }
    progress.advance();
  });
  return out;
}

Image projectByQuadrature(const LightField& lf, const ProjectionSpec& p, double D) {
  const LightFieldGeometry& g = lf.geometry();
  const double plo = lf.basis().primal.support().first, phi1 = lf.basis().primal.support().second;
  const QuadratureRule& rule = gaussLegendre(p.quadrature);
  // Half grid steps covering every view's support, each with the Gauss nodes.
  auto nodes = [&](double first, double spacing, int count) {
    std::vector<std::pair<double, double>> uw;  // position, weight
    const double a = first + plo * spacing, b = first + (count - 1 + phi1) * spacing;
    const int cells = static_cast<int>(std::ceil((b - a) / (0.5 * spacing) - 1e-9));
    for (int c = 0; c < cells; ++c) {
      const double lo = a + c * 0.5 * spacing, hi = std::min(b, lo + 0.5 * spacing);
      for (size_t q = 0; q < rule.nodes.size(); ++q)
        uw.emplace_back(0.5 * (lo + hi) + 0.5 * (hi - lo) * rule.nodes[q],
                        0.5 * (hi - lo) * rule.weights[q]);
    }
    return uw;
  };
  const auto un = nodes(g.uView(0), g.du, g.Nu), vn = nodes(g.vView(0), g.dv, g.Nv);
  const double px = p.width / p.resX, py = p.height / p.resY;
  const double x0 = p.centre.x - 0.5 * p.width, y0 = p.centre.y - 0.5 * p.height;
  const int ss = p.supersample;
  Image out(p.resX, p.resY, 3);
  Progress progress("project (quadrature)", p.resY);
  parallelFor(0, p.resY, [&](int64_t Y) {
    for (int X = 0; X < p.resX; ++X) {
      double sum[3] = {0, 0, 0};
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const double x = x0 + (X + (sx + 0.5) / ss) * px,
                       y = y0 + (static_cast<double>(Y) + (sy + 0.5) / ss) * py;
          for (const auto& [v, wv] : vn)
            for (const auto& [u, wu] : un) {
              // The ray from (u, v) on S to (x, y) on P, and where it meets M.
              const double f = g.d / D;
              const TwoPlaneRay r{u, v, u + (x - u) * f, v + (y - v) * f};
              const auto L = lf.radianceUnclamped(r, p.method);
              if (L[0] == 0 && L[1] == 0 && L[2] == 0) continue;
              const double R2 = (x - u) * (x - u) + (y - v) * (y - v) + D * D;
              const double geo = D * D / (R2 * R2);  // cos^2 / R^2 on P
              for (int c = 0; c < 3; ++c) sum[c] += wu * wv * geo * L[static_cast<size_t>(c)];
            }
        }
      for (int c = 0; c < 3; ++c)
        out.at(X, p.resY - 1 - static_cast<int>(Y), c) = static_cast<float>(sum[c] / (ss * ss));
    }
    progress.advance();
  });
  return out;
}

}  // namespace

Image project(const LightField& lf, const ProjectionSpec& p) {
  const LightFieldGeometry& g = lf.geometry();
  if (!std::isfinite(p.distance) || p.distance < 0)
    failParameter("distance", "must be >= 0, got {} m", p.distance);
  const double D = p.distance - g.zS;
  if (std::abs(D) < 1e-6 * g.d)
    failParameter("distance",
                  "{} m is the sampling plane S itself, where every ray through a point of S "
                  "meets; choose another distance",
                  p.distance);
  if (!(p.width > 0) || !(p.height > 0) || !std::isfinite(p.width) || !std::isfinite(p.height))
    failParameter("size", "must be positive, got {}x{} m", p.width, p.height);
  if (p.resX < 1 || p.resY < 1 || p.resX > kMaxImageSide || p.resY > kMaxImageSide)
    failParameter("plane resolution", "must be between 1x1 and {}x{}, got {}x{}", kMaxImageSide,
                  kMaxImageSide, p.resX, p.resY);
  if (p.quadrature < 1 || p.quadrature > 16) failParameter("quadrature", "must be in [1, 16]");
  if (p.supersample < 1 || p.supersample > 16) failParameter("supersample", "must be in [1, 16]");
  Image img = p.method == Reconstruction::Exact && !p.forceQuadrature
                  ? projectExact(lf, p, D)
                  : projectByQuadrature(lf, p, D);
  if (p.clamp)
    for (float& v : img.data()) v = std::max(v, 0.0f);
  return img;
}

void writeProjection(const std::filesystem::path& path, const Image& irradiance, double exposure) {
  const std::string ext = lowerExtension(path);
  if (ext == ".exr") return writeExr(path, irradiance);
  if (ext == ".pfm") return writePfm(path, irradiance);
  if (ext != ".png") fail("{}: write the projection as .exr, .pfm or .png", path.string());
  writeToneMapped(path, irradiance, toneMapScale(irradiance) * std::exp2(exposure));
}

Image viewMosaic(const LightField& lf, int gap) {
  const LightFieldGeometry& g = lf.geometry();
  Image m(g.Nu * (g.W + gap) - gap, g.Nv * (g.H + gap) - gap, 3, 0.0f);
  for (int n = 0; n < g.Nv; ++n)
    for (int mm = 0; mm < g.Nu; ++mm)
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) {
          const Color e = lf.E(mm, n, k, j);
          float* p = m.pixel(mm * (g.W + gap) + k, (g.Nv - 1 - n) * (g.H + gap) + (g.H - 1 - j));
          p[0] = static_cast<float>(std::max(0.0, e.r));
          p[1] = static_cast<float>(std::max(0.0, e.g));
          p[2] = static_cast<float>(std::max(0.0, e.b));
        }
  return m;
}

}  // namespace luxfield
