#include "luxfield/render/pathtracer.h"

#include <atomic>

#include <cmath>

#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"

namespace luxfield {

PathTracer::PathTracer(const Scene& scene, int maxDepth) : scene_(scene), maxDepth_(maxDepth) {
  for (size_t i = 0; i < scene.lights.size(); ++i)
    if (!scene.lights[i]->pathTraceable())
      fail(
          "scene: lights[{}] ({}) can only be emitted, not evaluated: render it with photon "
          "mapping",
          i, scene.lights[i]->kind());
}

Color PathTracer::deltaIrradiance(Vec3 p, Vec3 n) const {
  Color E;
  for (const auto& l : scene_.lights) {
    if (!l->delta()) continue;
    const auto s = l->sampleLi(p, {0.5, 0.5, 0.5});
    if (!s) continue;
    const double c = dot(s->wi, n);
    if (c <= 0) continue;
    const Vec3 from = spawnPoint(p, n, s->wi);
    if (scene_.visible(from, from + s->wi * s->dist)) E += s->Li * c;
  }
  return E;
}

Color PathTracer::Li(Ray ray, Rng& rng) const {
  Color L, beta(1);
  bool specular = true;
  double prevPdf = 0;
  Vec3 prevP;
  const size_t nLights = scene_.lights.size();
  for (int depth = 0; depth < maxDepth_; ++depth) {
    SurfaceHit h;
    double tSurf = 0;
    const bool hitSurf = scene_.intersect(ray, h, tSurf);
    auto emitted = [&](int light, Color Le) {
      double w = 1;
      if (!specular) {
        const double pl = scene_.lightSelectionPdf(light) *
                          scene_.lights[static_cast<size_t>(light)]->pdfLi(prevP, ray.d);
        w = powerHeuristic(prevPdf, pl);
      }
      L += beta * Le * w;
    };
    // Impostors in front of the surface: their light, and the path goes on through them.
    scene_.forEachImpostor(ray, hitSurf ? tSurf : ray.tmax, emitted);
    if (!hitSurf) break;
    if (h.light >= 0) {
      emitted(h.light, scene_.lights[static_cast<size_t>(h.light)]->surfaceLe(h.ng, ray.d));
      break;
    }
    const Material* m = h.material;
    if (!m) break;
    const Frame frame = Frame::fromNormal(shadingNormal(h, ray.d));
    const Vec3 wo = frame.toLocal(-ray.d);
    // Next-event estimation.
    if (!m->delta() && nLights > 0) {
      const DiscreteSample pick = scene_.lightSelection().sample(rng.uniform());
      const double sel = scene_.lightSelectionPdf(static_cast<int>(pick.index));
      const Light& light = *scene_.lights[pick.index];
      const auto s = sel > 0 ? light.sampleLi(h.p, {rng.uniform(), rng.uniform(), rng.uniform()})
                             : std::nullopt;
      if (s && s->pdf > 0 && !s->Li.isBlack()) {
        const Vec3 wi = frame.toLocal(s->wi);
        const Color f = m->eval(wo, wi, h.uv);
        if (!f.isBlack()) {
          const Vec3 from = spawnPoint(h.p, h.ng, s->wi);
          const Vec3 to = h.p + s->wi * (s->dist * (1 - 1e-6));
          if (scene_.visible(from, to)) {
            const double w = light.delta() ? 1 : powerHeuristic(sel * s->pdf, m->pdf(wo, wi, h.uv));
            L += beta * f * s->Li * (std::abs(wi.z) * w / (sel * s->pdf));
          }
        }
      }
    } else {
      (void)rng.uniform();  // keep the random stream's layout independent of the material
    }
    // Continue the path.
    const std::optional<BsdfSample> bs =
        m->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
    if (!bs || !(bs->pdf > 0)) break;
    beta *= bs->f * (std::abs(bs->wi.z) / bs->pdf);
    if (beta.isBlack()) break;
    specular = bs->delta;
    prevPdf = bs->pdf;
    const Vec3 dir = frame.toWorld(bs->wi);
    ray = spawnRay(h.p, h.ng, dir);
    // MIS asks the light for the pdf of the very ray that may hit it: from the surface point
    // instead, a ray passing the edge of a light field's impostor could hit it while the pdf
    // query missed, weighting the hit 1 (a path a million times the pixel's mean, and a bias).
    prevP = ray.o;
    if (depth >= 3) {
      const double q = std::min(0.95, beta.max());
      if (rng.uniform() >= q) break;
      beta *= 1 / q;
    }
  }
  return L;
}

Image renderPath(const Scene& scene, const PathOptions& o, PathRenderStats* stats) {
  if (o.spp < 1) failParameter("spp", "must be at least 1");
  if (o.maxDepth < 1) failParameter("max depth", "must be at least 1");
  const PathTracer pt(scene, o.maxDepth);
  const Camera& cam = scene.camera;
  const int W = cam.resX, H = cam.resY;
  const int passes = o.passes > 0 ? std::min(o.passes, o.spp) : std::min(o.spp, 8);
  std::vector<double> sum(static_cast<size_t>(W) * H * 3, 0.0);
  std::atomic<int64_t> nonFinite{0};
  Progress progress("render (path)", static_cast<int64_t>(passes) * H);
  int done = 0;
  for (int pass = 0; pass < passes; ++pass) {
    const int spp = o.spp / passes + (pass < o.spp % passes ? 1 : 0);
    const uint64_t passSeed = o.seed ^ mixBits(static_cast<uint64_t>(pass) + 0x51ed);
    parallelFor(0, H, [&](int64_t y) {
      for (int x = 0; x < W; ++x) {
        Rng rng(passSeed,
                static_cast<uint64_t>(y) * static_cast<uint64_t>(W) + static_cast<uint64_t>(x));
        Color c;
        for (int s = 0; s < spp; ++s) {
          const Ray r = cam.generate(x + rng.uniform(), static_cast<double>(y) + rng.uniform(),
                                     {rng.uniform(), rng.uniform()});
          const Color l = pt.Li(r, rng);
          if (std::isfinite(l.r) && std::isfinite(l.g) && std::isfinite(l.b))
            c += l;
          else
            nonFinite.fetch_add(1, std::memory_order_relaxed);
        }
        double* p = &sum[(static_cast<size_t>(y) * W + static_cast<size_t>(x)) * 3];
        p[0] += c.r;
        p[1] += c.g;
        p[2] += c.b;
      }
      progress.advance();
    });
    done += spp;
  }
  progress.done();
  Image img(W, H, 3);
  for (size_t i = 0; i < sum.size(); ++i) img.data()[i] = static_cast<float>(sum[i] / done);
  if (stats) stats->nonFinite = nonFinite.load();
  return img;
}

}  // namespace luxfield
