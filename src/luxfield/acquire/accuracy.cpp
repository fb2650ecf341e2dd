#include "luxfield/acquire/accuracy.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "luxfield/basis/dual.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/luminaire/projector.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"

namespace luxfield {

std::pair<double, double> weightedRange(std::vector<std::pair<double, double>>& vw, double q) {
  if (vw.empty()) return {0, 0};
  std::sort(vw.begin(), vw.end());
  double total = 0;
  for (const auto& [v, w] : vw) total += w;
  double acc = 0, lo = vw.front().first, hi = vw.back().first;
  bool haveLo = false;
  for (const auto& [v, w] : vw) {
    acc += w;
    if (!haveLo && acc >= q * total) {
      lo = v;
      haveLo = true;
    }
    if (acc >= (1 - q) * total) {
      hi = v;
      break;
    }
  }
  return {lo, hi};
}

double BeamExtent::halfWidthAt(double z, double zS) const {
  const double t = z - zS;
  return std::max({std::abs(uMin + sxMin * t), std::abs(uMax + sxMax * t),
                   std::abs(uMin + sxMax * t), std::abs(uMax + sxMin * t)});
}
double BeamExtent::halfHeightAt(double z, double zS) const {
  const double t = z - zS;
  return std::max({std::abs(vMin + syMin * t), std::abs(vMax + syMax * t),
                   std::abs(vMin + syMax * t), std::abs(vMax + syMin * t)});
}

BeamExtent beamExtent(const Luminaire& lum, double zS, double quantile, int64_t photons,
                      uint64_t seed) {
  std::vector<std::pair<double, double>> u, v, sx, sy;
  Rng rng(seed, 0xbea3);
  for (int64_t i = 0; i < photons; ++i) {
    const auto ray = lum.sample(rng);
    if (!ray || !(ray->direction.z > 0)) continue;
    const double w = ray->power[0] + ray->power[1] + ray->power[2];
    if (!(w > 0)) continue;
    const double t = (zS - ray->origin.z) / ray->direction.z;
    const double ax = ray->direction.x / ray->direction.z, ay = ray->direction.y / ray->direction.z;
    u.push_back({ray->origin.x + ray->direction.x * t, w});
    v.push_back({ray->origin.y + ray->direction.y * t, w});
    sx.push_back({ax, w});
    sy.push_back({ay, w});
  }
  if (u.empty()) fail("{}: the model emits no light", lum.name());
  BeamExtent b;
  std::tie(b.uMin, b.uMax) = weightedRange(u, quantile);
  std::tie(b.vMin, b.vMax) = weightedRange(v, quantile);
  std::tie(b.sxMin, b.sxMax) = weightedRange(sx, quantile);
  std::tie(b.syMin, b.syMax) = weightedRange(sy, quantile);
  return b;
}

double farPlaneDistance(const Luminaire& lum) {
  if (const auto* p = dynamic_cast<const SlideProjector*>(&lum)) return p->params().focus;
  return 0.75;
}

EvaluationPlane evaluationPlane(const Luminaire& lum, const std::string& name, double z, int resX,
                                const BeamExtent& beam, double zS) {
  if (resX < 8) fail("evaluation resolution: at least 8 pixels wide, got {}", resX);
  EvaluationPlane e;
  e.name = name;
  e.plane.distance = z;
  // The box of what is brighter than 2 % of the peak on a coarse forward picture of the whole beam.
  double hw = beam.halfWidthAt(z, zS), hh = beam.halfHeightAt(z, zS);
  {
    ProjectionSpec wide;
    wide.distance = z;
    wide.width = 2 * hw;
    wide.height = 2 * hh;
    wide.resX = wide.resY = 96;
    const Image img = splatLuminaire(lum, wide, int64_t{1} << 21, 5);
    const PixelBox box = beamBox(img);
    double bx = 0, by = 0;
    if (!box.empty()) {
      auto edge = [](int i, int n, double size) {
        return std::abs(static_cast<double>(i) / n - 0.5) * size;
      };
      bx = std::max(edge(box.x0, img.width(), wide.width), edge(box.x1, img.width(), wide.width));
      by = std::max(edge(box.y0, img.height(), wide.height),
                    edge(box.y1, img.height(), wide.height));
    }
    if (bx > 0 && by > 0) {
      hw = bx;
      hh = by;
    }
  }
  hw *= 1.1;
  hh *= 1.1;
  // Square pixels of a whole number of tenths of a millimetre.
  const double pitch = std::max(1e-4, std::ceil(2 * hw / resX * 1e4) / 1e4);
  e.plane.resX = resX;
  e.plane.resY = std::max(8, 2 * static_cast<int>(std::ceil(hh / pitch)));
  e.plane.width = pitch * e.plane.resX;
  e.plane.height = pitch * e.plane.resY;
  return e;
}

std::vector<EvaluationPlane> defaultEvaluationPlanes(const Luminaire& lum, int resX, double zS) {
  const BeamExtent beam = beamExtent(lum, zS, kCoverageQuantile);
  const double far = farPlaneDistance(lum);
  return {evaluationPlane(lum, "far", far, resX, beam, zS),
          evaluationPlane(lum, "near", far / 4, resX, beam, zS)};
}

double truncatedFlux(const Luminaire& lum, const LightFieldGeometry& g, const std::string& basis,
                     Prefilter prefilter, int64_t photons, uint64_t seed) {
  const BasisPair pair = makeBasisPair(basis);
  const bool dual = prefilter == Prefilter::Dual;
  const double half =
      dual ? std::max(-pair.dual.phiDual.support().first, pair.dual.phiDual.support().second) : 0.5;
  constexpr int64_t kChunk = 1 << 14;
  const int64_t chunks = std::max<int64_t>(1, photons / kChunk);
  std::vector<double> held(static_cast<size_t>(chunks)), all(static_cast<size_t>(chunks));
  parallelFor(0, chunks, [&](int64_t c) {
    Rng rng(seed, static_cast<uint64_t>(c));
    double h = 0, a = 0;
    for (int64_t i = 0; i < kChunk; ++i) {
      const auto ray = lum.sample(rng);
      if (!ray) continue;
      const double p = (ray->power[0] + ray->power[1] + ray->power[2]) / 3;
      a += p;
      if (!(ray->direction.z > 0)) continue;
      const TwoPlaneRay r = toTwoPlane(g, ray->origin, ray->direction);
      const int K = static_cast<int>(std::floor((r.s - g.s0()) / g.ds)),
                J = static_cast<int>(std::floor((r.t - g.t0()) / g.dt));
      double w = 0;
      const int m0 = std::max(0, static_cast<int>(std::ceil((r.u - g.uView(0)) / g.du - half)));
      const int m1 =
          std::min(g.Nu - 1, static_cast<int>(std::floor((r.u - g.uView(0)) / g.du + half)));
      const int n0 = std::max(0, static_cast<int>(std::ceil((r.v - g.vView(0)) / g.dv - half)));
      const int n1 =
          std::min(g.Nv - 1, static_cast<int>(std::floor((r.v - g.vView(0)) / g.dv + half)));
      for (int nn = n0; nn <= n1; ++nn)
        for (int m = m0; m <= m1; ++m) {
          const int k = K - g.offsetS(m), j = J - g.offsetT(nn);
          if (k < 0 || k >= g.W || j < 0 || j >= g.H) continue;
          const double x = (r.u - g.uView(m)) / g.du, y = (r.v - g.vView(nn)) / g.dv;
          if (dual)
            w += pair.dual.phiDual(x) * pair.dual.phiDual(y);
          else if (std::abs(x) < 0.5 && std::abs(y) < 0.5)
            w += 1;
        }
      h += p * w;
    }
    held[static_cast<size_t>(c)] = h;
    all[static_cast<size_t>(c)] = a;
  });
  double h = 0, a = 0;
  for (int64_t c = 0; c < chunks; ++c) {
    h += held[static_cast<size_t>(c)];
    a += all[static_cast<size_t>(c)];
  }
  return a > 0 ? std::clamp(1 - h / a, 0.0, 1.0) : 0.0;
}

nlohmann::json simulationSpecToJson(const SimulationSpec& s) {
  return {{"setup", toString(s.setup)},
          {"basis", s.basis},
          {"prefilter", toString(s.prefilter)},
          {"idealFilter", s.idealFilter},
          {"printDpi", s.printDpi},
          {"accuracy", s.accuracy},
          {"integrator", toString(s.integrator)},
          {"maxSamplesPerPixel", s.maxSamplesPerPixel},
          {"maxPhotons", s.maxPhotons},
          {"seed", s.seed},
          {"noise",
           {{"enabled", s.noise.enabled},
            {"fullWell", s.noise.fullWell},
            {"readNoise", s.noise.readNoise},
            {"darkCurrent", s.noise.darkCurrent},
            {"bits", s.noise.bits},
            {"median5x5", s.noise.median5x5}}},
          {"screenAlbedo", s.screenAlbedo},
          {"cameraDistance", s.cameraDistance}};
}

SimulationSpec simulationSpecFromJson(const nlohmann::json& j, const LightFieldGeometry& geometry) {
  try {
    SimulationSpec s;
    s.geometry = geometry;
    s.setup = j.at("setup").get<std::string>() == "B" ? Setup::B : Setup::A;
    s.basis = j.at("basis").get<std::string>();
    s.prefilter = withContext("provenance: simulator.spec",
                              [&] { return parsePrefilter(j.at("prefilter").get<std::string>()); });
    s.idealFilter = j.at("idealFilter").get<bool>();
    s.printDpi = j.at("printDpi").get<double>();
    s.accuracy = j.at("accuracy").get<double>();
    s.integrator = withContext("provenance: simulator.spec", [&] {
      return parseIntegrator(j.at("integrator").get<std::string>());
    });
    s.maxSamplesPerPixel = j.at("maxSamplesPerPixel").get<int>();
    s.maxPhotons = j.at("maxPhotons").get<int64_t>();
    s.seed = j.at("seed").get<uint64_t>();
    const auto& n = j.at("noise");
    s.noise = {n.at("enabled").get<bool>(),     n.at("fullWell").get<double>(),
               n.at("readNoise").get<double>(), n.at("darkCurrent").get<double>(),
               n.at("bits").get<int>(),         n.at("median5x5").get<bool>()};
    s.screenAlbedo = j.at("screenAlbedo").get<double>();
    s.cameraDistance = j.at("cameraDistance").get<double>();
    return s;
  } catch (const nlohmann::json::exception& e) {
    fail("provenance: simulator.spec: {}", e.what());
  }
}

nlohmann::json ErrorBudget::toJson() const {
  nlohmann::json p = nlohmann::json::array();
  for (const PlaneBudget& b : planes)
    p.push_back({{"plane", b.name},
                 {"distance", b.distance},
                 {"total", b.total},
                 {"basisLimit", b.basisLimit},
                 {"print", b.print},
                 {"noise", b.noise},
                 {"sampling", b.sampling},
                 {"truthError", b.truthError}});
  return {{"planes", p},
          {"truncation", truncation},
          {"samplingRelativeRmse", samplingRelativeRmse},
          {"integrator", integrator},
          {"simulations", simulations},
          {"seconds", seconds}};
}

ErrorBudget errorBudget(const Luminaire& lum, const SimulationSpec& spec,
                        const LightField& measured, const std::vector<EvaluationPlane>& planes,
                        const BudgetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ErrorBudget out;
  out.samplingRelativeRmse = measured.info()
                                 .provenance.value("simulator", nlohmann::json::object())
                                 .value("samplingRelativeRmse",
                                        measured.info()
                                            .provenance.value("simulator", nlohmann::json::object())
                                            .value("integralRelativeError", 0.0));
  out.integrator = measured.info()
                       .provenance.value("simulator", nlohmann::json::object())
                       .value("integrator", "");
  const bool exact = out.integrator == "exact";
  std::vector<Image> truth, total;
  for (const EvaluationPlane& e : planes) {
    GroundTruthSpec gt;
    gt.plane = e.plane;
    gt.targetRelativeRmse = options.truthAccuracy;
    gt.maxPhotons = options.truthMaxPhotons;
    const GroundTruthResult r = projectLuminaire(lum, gt);
    truth.push_back(r.irradiance);
    total.push_back(project(measured, e.plane));
    PlaneBudget b;
    b.name = e.name;
    b.distance = e.plane.distance;
    b.truthError = r.relativeRmse;
    b.total = relativeRmseY(total.back(), truth.back());
    out.planes.push_back(b);
  }
  out.truncation = truncatedFlux(lum, spec.geometry, spec.basis, spec.prefilter);
  if (options.parts) {
    auto projections = [&](const LightField& lf) {
      std::vector<Image> v;
      for (const EvaluationPlane& e : planes) v.push_back(project(lf, e.plane));
      return v;
    };
    // Without noise (same seed: the same sampling).
    std::vector<Image> quiet = total;
    SimulationSpec s = spec;
    if (spec.noise.enabled) {
      s.noise.enabled = false;
      s.noise.median5x5 = false;
      quiet = projections(simulate(lum, s));
      ++out.simulations;
      for (size_t i = 0; i < planes.size(); ++i)
        out.planes[i].noise = relativeDifferenceY(total[i], quiet[i], truth[i]);
    }
    // The ideal dual instead of the printed slides.
    std::vector<Image> ideal = quiet;
    if (spec.prefilter == Prefilter::Dual && !spec.idealFilter) {
      s.idealFilter = true;
      ideal = projections(simulate(lum, s));
      ++out.simulations;
      for (size_t i = 0; i < planes.size(); ++i)
        out.planes[i].print = relativeDifferenceY(quiet[i], ideal[i], truth[i]);
    }
    // The sampling error: the ideal measurement again with another seed.
    if (!exact) {
      SimulationSpec s2 = s;
      s2.idealFilter = spec.prefilter == Prefilter::Dual ? true : s.idealFilter;
      s2.seed = spec.seed + 0x5eed;
      const std::vector<Image> other = projections(simulate(lum, s2));
      ++out.simulations;
      for (size_t i = 0; i < planes.size(); ++i)
        out.planes[i].sampling = relativeDifferenceY(ideal[i], other[i], truth[i]) / std::sqrt(2.0);
    }
    for (size_t i = 0; i < planes.size(); ++i) {
      PlaneBudget& b = out.planes[i];
      const double e = relativeRmseY(ideal[i], truth[i]);
      b.basisLimit =
          std::sqrt(std::max(0.0, e * e - b.sampling * b.sampling - b.truthError * b.truthError));
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

BlurKernel basisKernel(const std::string& basis, Prefilter prefilter) {
  const BasisPair pair = makeBasisPair(basis);
  BlurKernel k;
  k.step = 1.0 / 64;
  const int half = 4 * 64;
  k.k.assign(2 * half + 1, 0.0);
  constexpr int kSub = 256;
  for (int i = -half; i <= half; ++i) {
    const double x = i * k.step;
    double v = 0;
    if (prefilter == Prefilter::Pinhole) {
      v = pair.primal.eval(x);
    } else if (prefilter == Prefilter::Box) {
      v = pair.primal.antiderivative(x + 0.5) - pair.primal.antiderivative(x - 0.5);
    } else {
      // integral phi(y) phiDual(y - x) dy over phi's support [-1, 1] (midpoint rule).
      const auto [lo, hi] = pair.primal.support();
      const double h = (hi - lo) / kSub;
      for (int j = 0; j < kSub; ++j) {
        const double y = lo + (j + 0.5) * h;
        v += pair.primal.eval(y) * pair.dual.phiDual(y - x) * h;
      }
    }
    k.k[static_cast<size_t>(i + half)] = v;
  }
  double sum = 0;
  for (double v : k.k) sum += v * k.step;
  for (double& v : k.k) v /= sum;
  return k;
}

namespace {

// Pixel taps w(n) = integral K(z) max(0, 1 - |n p - z| / p) dz of the image-plane kernel
// K = (kernel on S scaled by alpha metres per grid unit) * (triangle of half width beta).
std::vector<double> pixelTaps(const BlurKernel& ks, double alpha, double beta, double p) {
  const double h = p / 16;
  const int triTaps = 32;
  double reach = 0;
  const int half = static_cast<int>(ks.k.size() / 2);
  for (int i = 0; i < static_cast<int>(ks.k.size()); ++i)
    if (ks.k[static_cast<size_t>(i)] != 0)
      reach = std::max(reach, std::abs((i - half) * ks.step) * alpha);
  reach += beta + p;
  const int nb = static_cast<int>(std::ceil(reach / h));
  std::vector<double> fine(2 * static_cast<size_t>(nb) + 1, 0.0);
  for (int i = 0; i < static_cast<int>(ks.k.size()); ++i) {
    const double a = (i - half) * ks.step * alpha, wa = ks.k[static_cast<size_t>(i)] * ks.step;
    if (wa == 0) continue;
    for (int j = 0; j < triTaps; ++j) {
      // The triangle on [-1, 1] by its quantiles: b = +-(1 - sqrt(1 - q)), equal weights.
      const double q = (j + 0.5) / triTaps;
      const double b = (q < 0.5 ? -1 : 1) * (1 - std::sqrt(1 - std::abs(2 * q - 1))) * beta;
      const int bin = std::clamp(static_cast<int>(std::lround((a + b) / h)), -nb, nb);
      fine[static_cast<size_t>(bin + nb)] += wa / triTaps;
    }
  }
  const int nt = static_cast<int>(std::ceil(reach / p)) + 1;
  std::vector<double> taps(2 * static_cast<size_t>(nt) + 1, 0.0);
  for (int n = -nt; n <= nt; ++n) {
    double w = 0;
    for (int b = -nb; b <= nb; ++b)
      w += fine[static_cast<size_t>(b + nb)] * std::max(0.0, 1 - std::abs(n * p - b * h) / p);
    taps[static_cast<size_t>(n + nt)] = w;
  }
  return taps;
}

}  // namespace

Image predictedReconstruction(const Image& truth, const ProjectionSpec& plane,
                              const BlurKernel& kernelS, double du, double ds, double d, double zS,
                              bool alignedM) {
  const double D = plane.distance - zS;
  const double alpha = std::abs(1 - D / d) * du, beta = alignedM ? 0.0 : D / d * ds;
  const std::vector<double> tx = pixelTaps(kernelS, alpha, beta, plane.width / plane.resX);
  const std::vector<double> ty = pixelTaps(kernelS, alpha, beta, plane.height / plane.resY);
  const int W = truth.width(), H = truth.height(), C = truth.channels();
  Image tmp(W, H, C, 0.0f), out(W, H, C, 0.0f);
  const int hx = static_cast<int>(tx.size() / 2), hy = static_cast<int>(ty.size() / 2);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < C; ++c) {
        double v = 0;
        for (int i = -hx; i <= hx; ++i) {
          const int xx = x - i;
          if (xx >= 0 && xx < W) v += tx[static_cast<size_t>(i + hx)] * truth.at(xx, y, c);
        }
        tmp.at(x, y, c) = static_cast<float>(v);
      }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < C; ++c) {
        double v = 0;
        for (int i = -hy; i <= hy; ++i) {
          const int yy = y - i;
          if (yy >= 0 && yy < H) v += ty[static_cast<size_t>(i + hy)] * tmp.at(x, yy, c);
        }
        out.at(x, y, c) = static_cast<float>(v);
      }
  return out;
}

}  // namespace luxfield
