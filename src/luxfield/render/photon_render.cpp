// The photon-map renderer (docs/PHOTONS.md): camera rays, the direct light (map, sampled or
// guided), final gathering over the irradiance points, caustics from their own map.
#include "luxfield/render/photonmap.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <mutex>
#include <queue>

#include "luxfield/render/pathtracer.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"

namespace luxfield {

namespace {

// Photons whose own surface normal is within 60 degrees of the query's count as the same surface
// in the direct and caustic maps' estimates at edges (facets of a tessellated curve and a disc
// across a sphere of radius down to the disc's pass; faces meeting at a right angle do not).
constexpr double kSameSurfaceCos = 0.5;

class PhotonRenderer {
 public:
  PhotonRenderer(const Scene& scene, const PhotonMaps& maps, const PhotonRenderOptions& o)
      : scene_(scene), maps_(maps), o_(o), sharp_(o.density) {
    if (o.directRadius > 0) sharp_.maxRadius = o.directRadius;
    for (size_t i = 0; i < scene.lights.size(); ++i)
      if (!scene.lights[i]->pathTraceable() && o.direct != DirectMode::Map)
        failParameter("direct mode",
                      "lights[{}] ({}) can only be emitted: direct light from the direct photon "
                      "map (map) is the only mode for it",
                      i, scene.lights[i]->kind());
  }

  void precompute() {
    irradiance_ =
        IrradiancePoints(maps_, o_.irradiancePoints, o_.irradianceGlobalShare, o_.density);
  }

  // Radiance estimate f * power / (pi r^2) from one map, searched with the density options d;
  // with edges, only the part of the disc that lies on the surface counts (edgeShare).
  Color estimate(const PhotonMap& map, const SurfaceHit& h, const Frame& frame, Vec3 wo,
                 const DensityOptions& d, bool edges = false) const {
    thread_local PhotonMap::Neighbours nb;
    thread_local std::vector<uint8_t> keep;
    // At edges, photons of this surface only: those of a face meeting it at an edge (the top face
    // above the front face of a block, a wall beside the floor) would otherwise be moved onto the
    // tangent plane and counted as this surface's light beyond its edge (+38 % in the pixel row
    // below a block's lit top edge, TheDirectMapAgreesWithThePathTracerBelowAConvexEdge).
    DensityOptions own = d;
    if (edges) own.minNormalCos = std::max(d.minNormalCos, kSameSurfaceCos);
    map.nearest(h.p, frame.n, own, nb);
    if (nb.index.empty() || !(nb.radius2 > 0)) return {};
    keep.clear();
    const double share = edges ? edgeShare(map, nb, h, frame, own, keep) : 1.0;
    Color sum;
    for (size_t j = 0; j < nb.index.size(); ++j) {
      if (!keep.empty() && !keep[j]) continue;
      const uint32_t i = nb.index[j];
      sum += h.material->eval(wo, frame.toLocal(-map.direction(i)), h.uv) * map.power(i) *
             PhotonMap::kernelWeight(d.kernel, nb.dist2[j], nb.radius2);
    }
    return sum / (kPi * nb.radius2 * share);
  }

  // The surface at the point q of the tangent plane at x (normal n, disc radius r): a probe from
  // 0.3 r above the plane to 0.3 r below it meets a surface within 60 degrees of the plane
  // (facets of a curved surface included), and no wall stands between x and q (a ray across,
  // 0.1 r above the plane: beyond a concave corner the plane runs into the wall, whose photons
  // are not this surface's).
  bool surfaceAt(Vec3 x, Vec3 n, Vec3 q, double r) const {
    SurfaceHit hit;
    double t = 0;
    const double eps = 0.3 * r;
    const Ray probe{q + n * eps, -n, 0, 2 * eps};
    if (!scene_.intersect(probe, hit, t) || std::abs(dot(hit.ng, n)) < 0.5) return false;
    const Ray across{x + n * (0.1 * r), q - x, 0, 1};
    return !scene_.intersect(across, hit, t);
  }

  // The share of the estimate's disc (weighted by the kernel) that lies on the surface, where it
  // ends within the disc (an open edge, a convex edge, the foot of a wall); keep[j]: photon j
  // lies on that part (empty: all do). The photons are put in their eighths of the disc on the
  // tangent plane (as the search measured them: moved along their direction, or straight onto
  // it). Where every eighth holds one the surface is taken to go on. Otherwise each eighth is
  // probed at 3/4 of the radius on its middle (surfaceAt); those without surface are off.
  //   - One run of at most four off eighths is a straight edge (at any distance h < r from x it
  //     leaves at most half the disc): its distance is found by bisection along the run's middle
  //     (six probes, to r / 85), and the share is the kernel's weight below that chord
  //     (chordShare), exact for a straight edge whatever the kernel. The photons beyond the chord
  //     are left out.
  //   - Anything else (a corner, a slot) keeps the eighths: the share is the on eighths' (exact
  //     for a radial kernel), and the photons in off eighths are left out.
  // Estimates from fewer than a quarter of k photons are left as they are (they are small, and
  // probing them costs most); at least one eighth stays on.
  double edgeShare(const PhotonMap& map, const PhotonMap::Neighbours& nb, const SurfaceHit& h,
                   const Frame& frame, const DensityOptions& d, std::vector<uint8_t>& keep) const {
    keep.clear();
    if (4 * nb.index.size() < static_cast<size_t>(d.k)) return 1;
    const Vec3 x = h.p, n = frame.n;
    const double minCos = std::max(1e-6, d.tangentMinCos);
    thread_local std::vector<Vec2> plane;  // the photons' offsets on the tangent plane (s, t)
    plane.resize(nb.index.size());
    uint32_t occupied = 0;
    for (size_t j = 0; j < nb.index.size(); ++j) {
      const uint32_t i = nb.index[j];
      const Vec3 p = map.position(i), dir = map.direction(i);
      Vec3 v = p - x;
      const double dn = dot(dir, n);
      if (d.tangentPlane && std::abs(dn) > minCos)
        v = v + dir * (dot(x - p, n) / dn);
      else
        v = v - n * dot(v, n);
      plane[j] = {dot(v, frame.s), dot(v, frame.t)};
      occupied |= 1u << octant(plane[j].x, plane[j].y);
    }
    if (occupied == 0xffu) return 1;
    const double r = std::sqrt(nb.radius2);
    auto at = [&](double angle, double t) {
      return x + (frame.s * std::cos(angle) + frame.t * std::sin(angle)) * (t * r);
    };
    uint32_t off = 0;
    for (int s = 0; s < 8; ++s)
      if (!surfaceAt(x, n, at((s + 0.5) * (kPi / 4), 0.75), r)) off |= 1u << s;
    if (off == 0 || off == 0xffu) return 1;
    // One cyclic run of off eighths: its first eighth and length.
    int first = -1, runs = 0, count = std::popcount(off);
    for (int s = 0; s < 8; ++s)
      if ((off >> s & 1u) && !(off >> ((s + 7) % 8) & 1u)) {
        first = s;
        ++runs;
      }
    keep.assign(nb.index.size(), 1);
    if (runs == 1 && count <= 4) {
      const double angle = (first + 0.5 * count) * (kPi / 4);
      double lo = 0, hi = 0.75;
      for (int step = 0; step < 6; ++step) {
        const double mid = 0.5 * (lo + hi);
        (surfaceAt(x, n, at(angle, mid), r) ? lo : hi) = mid;
      }
      const double edge = 0.5 * (lo + hi), ca = std::cos(angle), sa = std::sin(angle);
      for (size_t j = 0; j < plane.size(); ++j)
        if (plane[j].x * ca + plane[j].y * sa > edge * r) keep[j] = 0;
      return chordShare(d.kernel, edge);
    }
    for (size_t j = 0; j < plane.size(); ++j)
      if (off >> octant(plane[j].x, plane[j].y) & 1u) keep[j] = 0;
    return 1 - count / 8.0;
  }

  // The kernel's weight over the part of the unit disc below the chord y = c (0 <= c <= 1),
  // over its weight on the whole disc: (pi - integral_c^1 g(y) dy) / pi, g the kernel integrated
  // across the disc at height y (box: 2 w, epanechnikov: 8/3 w^3, cone:
  // 3 w - 3/2 y^2 ln((1 + w) / (1 - w)), w = sqrt(1 - y^2)), from a table of 257 heights.
  static double chordShare(DensityKernel kernel, double c) {
    constexpr int kSteps = 256;
    static const auto tables = [] {
      std::array<std::array<double, kSteps + 1>, 3> t{};
      for (int k = 0; k < 3; ++k) {
        auto g = [k](double y) {
          const double w = std::sqrt(std::max(0.0, 1 - y * y));
          if (k == 0) return 2 * w;
          if (k == 1) return 8.0 / 3.0 * w * w * w;
          return w >= 1 ? 3.0 : 3 * w - 1.5 * y * y * std::log((1 + w) / std::max(1e-300, 1 - w));
        };
        // Above each height, by Simpson's rule on 64 panels per table step, from the top down.
        t[static_cast<size_t>(k)][kSteps] = 0;
        for (int i = kSteps - 1; i >= 0; --i) {
          const double a = static_cast<double>(i) / kSteps, b = static_cast<double>(i + 1) / kSteps;
          double sum = 0;
          constexpr int kPanels = 64;
          for (int p = 0; p < kPanels; ++p) {
            const double y0 = a + (b - a) * p / kPanels, y1 = a + (b - a) * (p + 1) / kPanels;
            sum += (y1 - y0) / 6 * (g(y0) + 4 * g(0.5 * (y0 + y1)) + g(y1));
          }
          t[static_cast<size_t>(k)][static_cast<size_t>(i)] =
              t[static_cast<size_t>(k)][static_cast<size_t>(i) + 1] + sum;
        }
      }
      return t;
    }();
    const auto& t = tables[kernel == DensityKernel::Box            ? 0
                           : kernel == DensityKernel::Epanechnikov ? 1
                                                                   : 2];
    const double f = std::clamp(c, 0.0, 1.0) * kSteps;
    const int i = std::min(kSteps - 1, static_cast<int>(f));
    const double above = t[static_cast<size_t>(i)] +
                         (f - i) * (t[static_cast<size_t>(i) + 1] - t[static_cast<size_t>(i)]);
    return 1 - above / kPi;
  }

  // The sector of angle atan2(b, a) in eighths of a turn, 0-7.
  static int octant(double a, double b) {
    if (b >= 0) return a > 0 ? (b < a ? 0 : 1) : (b > -a ? 2 : 3);
    return a < 0 ? (-b < -a ? 4 : 5) : (-b > a ? 6 : 7);
  }

  Color directLight(const SurfaceHit& h, const Frame& frame, Vec3 wo, Rng& rng) const {
    if (o_.direct == DirectMode::Map)
      return estimate(maps_.direct, h, frame, wo, sharp_, o_.edgeCorrection);
    const size_t nLights = scene_.lights.size();
    if (nLights == 0) return {};
    // Light selection: by power (sample), or by the nearby direct photons' lights (guided,
    // mixed with 20 % of the power-based choice so every light keeps a chance).
    thread_local std::vector<double> weights, fromPhotons;
    weights.resize(nLights);
    for (size_t i = 0; i < nLights; ++i) weights[i] = scene_.lightSelectionPdf(static_cast<int>(i));
    if (o_.direct == DirectMode::Guided) {
      thread_local PhotonMap::Neighbours nb;
      maps_.direct.nearest(h.p, frame.n, o_.density, nb);
      fromPhotons.assign(nLights, 0.0);
      double total = 0;
      for (uint32_t i : nb.index) {
        const double l = maps_.direct.power(i).luminance();
        fromPhotons[static_cast<size_t>(maps_.direct.light(i))] += l;
        total += l;
      }
      if (total > 0)
        for (size_t i = 0; i < nLights; ++i)
          weights[i] = 0.2 * weights[i] + 0.8 * fromPhotons[i] / total;
    }
    Color L;
    for (int s = 0; s < o_.lightSamples; ++s) {
      double u = rng.uniform(), acc = 0;
      size_t li = 0;
      for (; li + 1 < nLights; ++li) {
        acc += weights[li];
        if (u < acc) break;
      }
      const double sel = weights[li];
      if (!(sel > 0)) continue;
      const auto ls =
          scene_.lights[li]->sampleLi(h.p, {rng.uniform(), rng.uniform(), rng.uniform()});
      if (!ls || !(ls->pdf > 0) || ls->Li.isBlack()) continue;
      const Vec3 wi = frame.toLocal(ls->wi);
      const Color f = h.material->eval(wo, wi, h.uv);
      if (f.isBlack()) continue;
      const Vec3 from = spawnPoint(h.p, h.ng, ls->wi);
      if (!scene_.visible(from, h.p + ls->wi * (ls->dist * (1 - 1e-6)))) continue;
      L += f * ls->Li * (std::abs(wi.z) / (sel * ls->pdf));
    }
    return L / o_.lightSamples;
  }

  // Radiance leaving y towards the gather ray's origin: the surface's diffuse reflectance over pi
  // times the precomputed irradiance there.
  Color gatherLookup(const SurfaceHit& y, const Frame& frame) const {
    return y.material->albedo(y.uv) * irradiance_.lookup(y.p, frame.n) / kPi;
  }

  Color indirect(const SurfaceHit& h, const Frame& frame, Vec3 wo, Rng& rng) const {
    if (!o_.finalGather) return estimate(maps_.global, h, frame, wo, o_.density);
    Color sum;
    for (int g = 0; g < o_.gatherRays; ++g) {
      const auto bs = h.material->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
      if (!bs || !(bs->pdf > 0)) continue;
      Color beta = bs->f * (std::abs(bs->wi.z) / bs->pdf);
      Vec3 dir = frame.toWorld(bs->wi);
      Ray ray = spawnRay(h.p, h.ng, dir);
      for (int bounce = 0; bounce < 8; ++bounce) {
        SurfaceHit y;
        double t = 0;
        if (!scene_.intersect(ray, y, t) || y.light >= 0 || !y.material) break;
        const Frame fy = Frame::fromNormal(shadingNormal(y, ray.d));
        const Vec3 woY = fy.toLocal(-ray.d);
        if (!y.material->delta()) {
          if (!y.material->albedo(y.uv)
                   .isBlack()) {  // diffuse: the precomputed irradiance, reflected
            sum += beta * gatherLookup(y, fy);
            break;
          }
          // Glossy: what it sends towards h depends on where its light comes from, which the
          // irradiance (and the albedo, 0) cannot say. Its direct light and caustics as at a camera
          // hit, then the gather path goes on by its BSDF to the surface its reflection sees.
          sum += beta * (directLight(y, fy, woY, rng) +
                         estimate(maps_.caustic, y, fy, woY, sharp_, o_.edgeCorrection));
        }
        const auto b2 =
            y.material->sample(woY, y.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
        if (!b2 || !(b2->pdf > 0)) break;
        beta *= b2->f * (std::abs(b2->wi.z) / b2->pdf);
        dir = fy.toWorld(b2->wi);
        ray = spawnRay(y.p, y.ng, dir);
      }
    }
    return sum / o_.gatherRays;
  }

  Color Li(Ray ray, Rng& rng) const {
    Color L, beta(1);
    for (int depth = 0; depth < o_.maxDepth; ++depth) {
      SurfaceHit h;
      double tSurf = 0;
      const bool hitSurf = scene_.intersect(ray, h, tSurf);
      // Impostors seen directly or through specular surfaces; the ray goes on through them.
      scene_.forEachImpostor(ray, hitSurf ? tSurf : ray.tmax,
                             [&](int, Color Le) { L += beta * Le; });
      if (!hitSurf) break;
      if (h.light >= 0)
        return L + beta * scene_.lights[static_cast<size_t>(h.light)]->surfaceLe(h.ng, ray.d);
      if (!h.material) break;
      const Frame frame = Frame::fromNormal(shadingNormal(h, ray.d));
      const Vec3 wo = frame.toLocal(-ray.d);
      if (!h.material->delta()) {
        L += beta * (directLight(h, frame, wo, rng) +
                     estimate(maps_.caustic, h, frame, wo, sharp_, o_.edgeCorrection) +
                     indirect(h, frame, wo, rng));
        break;
      }
      const auto bs = h.material->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
      if (!bs || !(bs->pdf > 0)) break;
      beta *= bs->f * (std::abs(bs->wi.z) / bs->pdf);
      const Vec3 dir = frame.toWorld(bs->wi);
      ray = spawnRay(h.p, h.ng, dir);
    }
    return L;
  }

 private:
  const Scene& scene_;
  const PhotonMaps& maps_;
  const PhotonRenderOptions& o_;
  DensityOptions
      sharp_;  // the direct and caustic maps' estimates: o_.density within o_.directRadius
  IrradiancePoints irradiance_;
};

}  // namespace

Image renderPhotonMap(const Scene& scene, const PhotonRenderOptions& o, PhotonRenderStats* stats) {
  if (o.spp < 1 || o.gatherRays < 1 || o.lightSamples < 1)
    failParameter("spp", "camera samples, gather rays and light samples must each be at least 1");
  if (o.density.k < 1 || !(o.density.maxRadius > 0))
    fail("photonmap: k must be at least 1 and the radius positive");
  const PhotonMaps maps = tracePhotons(scene, o.photons, o.seed, o.maxDepth, o.photonNumbers);
  PhotonRenderer renderer(scene, maps, o);
  const auto t1 = std::chrono::steady_clock::now();
  if (o.finalGather) renderer.precompute();
  const auto t2 = std::chrono::steady_clock::now();
  const Camera& cam = scene.camera;
  const int W = cam.resX, H = cam.resY;
  Image img(W, H, 3);
  Progress progress("render (photon map)", H);
  const uint64_t seed = o.seed ^ 0x72656e646572ULL;
  std::atomic<int64_t> nonFinite{0};
  parallelFor(0, H, [&](int64_t y) {
    for (int x = 0; x < W; ++x) {
      Rng rng(seed, static_cast<uint64_t>(y) * static_cast<uint64_t>(W) + static_cast<uint64_t>(x));
      Color c;
      for (int s = 0; s < o.spp; ++s) {
        const Ray r = cam.generate(x + rng.uniform(), static_cast<double>(y) + rng.uniform(),
                                   {rng.uniform(), rng.uniform()});
        const Color l = renderer.Li(r, rng);
        if (std::isfinite(l.r) && std::isfinite(l.g) && std::isfinite(l.b))
          c += l;
        else
          nonFinite.fetch_add(1, std::memory_order_relaxed);
      }
      c = c / o.spp;
      float* p = img.pixel(x, static_cast<int>(y));
      p[0] = static_cast<float>(c.r);
      p[1] = static_cast<float>(c.g);
      p[2] = static_cast<float>(c.b);
    }
    progress.advance();
  });
  progress.done();
  const auto t3 = std::chrono::steady_clock::now();
  if (stats) {
    stats->tableSeconds = scene.tableSeconds;
    stats->emitSeconds = maps.emitSeconds;
    stats->precomputeSeconds = std::chrono::duration<double>(t2 - t1).count();
    stats->renderSeconds = std::chrono::duration<double>(t3 - t2).count();
    stats->emitted = maps.emitted;
    stats->stored = maps.stored();
    stats->nonFinite = nonFinite.load();
  }
  return img;
}

}  // namespace luxfield
