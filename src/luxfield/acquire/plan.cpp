#include "luxfield/acquire/plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "luxfield/basis/dual.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/luminaire/projector.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/warp.h"

namespace luxfield {

namespace {

class ConeBeam final : public Luminaire {
 public:
  ConeBeam(double aperture, double beam) : R_(aperture / 2), beta_(beam / 2) {}
  std::string name() const override { return "cone"; }
  nlohmann::json parameters() const override { return {{"aperture", 2 * R_}, {"beam", 2 * beta_}}; }
  Color radiance(Vec3 o, Vec3 w) const override {
    if (!(w.z > 0) || w.z < std::cos(beta_)) return {0, 0, 0};
    const double t = o.z / w.z;
    const double x = o.x - w.x * t, y = o.y - w.y * t;
    return x * x + y * y <= R_ * R_ ? Color{1, 1, 1} : Color{0, 0, 0};
  }
  std::optional<EmittedRay> sample(Rng& rng) const override {
    const Vec2 disk = sampleUniformDisk({rng.uniform(), rng.uniform()});
    const double s2 = std::sin(beta_) * std::sin(beta_);
    EmittedRay ray;
    ray.origin = {R_ * disk.x, R_ * disk.y, 0};
    ray.direction = sampleCosineCone({rng.uniform(), rng.uniform()}, s2);
    const double flux = kPi * R_ * R_ * kPi * s2;
    ray.power = {flux, flux, flux};
    ray.pdf = 1 / (kPi * R_ * R_ * kPi * s2);
    return ray;
  }
  Color totalFlux() const override {
    const double f = kPi * R_ * R_ * kPi * std::sin(beta_) * std::sin(beta_);
    return {f, f, f};
  }
  ExitRegion exitRegion() const override { return {-R_, R_, -R_, R_, beta_}; }

 private:
  double R_, beta_;
};

std::string setupName(Setup s) { return s == Setup::A ? "A" : "B"; }

// The share of the target the blur model's prediction may take; the rest (in quadrature) is for
// sampling, print, truncation and what the model leaves out.
constexpr double kBlurShare = 0.7;
// The share of the target a pilot-corrected prediction may take (the pilot holds the aliasing and
// the sampling noise; print, sensor noise and truncation have the rest, in quadrature: 44 %).
constexpr double kPilotShare = 0.9;

}  // namespace

std::unique_ptr<Luminaire> makeConeBeam(double aperture, double beamFullAngle) {
  if (!(aperture > 0) || !std::isfinite(aperture)) failParameter("aperture", "must be a positive length");
  if (!(beamFullAngle > 0) || !(beamFullAngle < kPi * 0.9)) failParameter("beam", "must be in (0, 162deg)");
  return std::make_unique<ConeBeam>(aperture, beamFullAngle);
}

Plan planMeasurement(const Luminaire& lum, const PlanRequest& req) {
  if (!(req.accuracy > 0) || req.accuracy >= 1) failParameter("accuracy", "must be in (0, 100%), got {}", req.accuracy);
  if (!(req.gap > 0)) failParameter("gap", "must be positive");
  if (req.maxViews < 3) failParameter("max views", "at least 3");
  if (req.setup != "auto" && req.setup != "A" && req.setup != "B") failParameter("setup", "auto, A or B, got '{}'", req.setup);
  Plan plan;
  plan.request = req;
  plan.luminaire = lum.name();
  const double zFar = req.zFar > 0 ? req.zFar : farPlaneDistance(lum);
  const double zNear = req.zNear > 0 ? req.zNear : zFar / 4;
  if (!(zNear < zFar)) failParameter("distances", "the near plane ({} m) must be before the far plane ({} m)", zNear, zFar);
  if (!(zNear > req.gap)) failParameter("distances", "the near plane ({} m) must lie beyond S (the gap, {} m)", zNear, req.gap);
  plan.beam = beamExtent(lum, req.gap, kCoverageQuantile);
  plan.planes = {evaluationPlane(lum, "far", zFar, req.resX, plan.beam, req.gap),
                 evaluationPlane(lum, "near", zNear, req.resX, plan.beam, req.gap)};
  std::vector<Image> truth, noise;
  std::vector<double> truthError;
  for (const EvaluationPlane& e : plan.planes) {
    GroundTruthSpec gt;
    gt.plane = e.plane;
    gt.targetRelativeRmse = 0.01;
    gt.maxPhotons = int64_t{1} << 27;
    gt.seed = req.seed + 101;
    const GroundTruthResult r = projectLuminaire(lum, gt);
    truth.push_back(r.irradiance);
    truthError.push_back(r.relativeRmse);
    // White noise of the truth's size: what the blur takes away from the truth's own noise.
    Image n(e.plane.resX, e.plane.resY, 1);
    Rng rng(req.seed, 0x401e);
    for (float& x : n.data()) x = static_cast<float>(rng.normal());
    noise.push_back(std::move(n));
  }
  const BlurKernel kernel = basisKernel(req.basis, req.prefilter);
  const BasisPair pair = makeBasisPair(req.basis);
  const double dualHalf = req.prefilter == Prefilter::Dual ? 0.5 * pair.dualWidthInSteps() : 0.5;
  const bool exact = dynamic_cast<const SlideProjector*>(&lum) != nullptr;
  const BeamExtent& b = plan.beam;
  const double halfU = std::max({std::abs(b.uMin), std::abs(b.uMax), 1e-4});
  const double halfV = std::max({std::abs(b.vMin), std::abs(b.vMax), 1e-4});
  // The windows hold what reaches the far plane's picture (light beyond it is truncation, which
  // the budget reports).
  // Slopes from the beam's extreme tails (5e-5 of the flux): the rays to a slide's corners through
  // the far side of a lens matter on the far plane however little flux they carry.
  const BeamExtent tails = beamExtent(lum, req.gap, 5e-5);
  const double slopeX = std::min(std::max(std::abs(tails.sxMin), std::abs(tails.sxMax)),
                                 (0.5 * plan.planes[0].plane.width + halfU) / (zFar - req.gap));
  const double slopeY = std::min(std::max(std::abs(tails.syMin), std::abs(tails.syMax)),
                                 (0.5 * plan.planes[0].plane.height + halfV) / (zFar - req.gap));
  const double pFar = plan.planes[0].plane.width / plan.planes[0].plane.resX;
  // The pilot's corrections of the blur model per plane (1 and 0 before any pilot): its error
  // times `factor`, at least `floor`; and the share of the target the prediction may take.
  std::vector<double> factor(plan.planes.size(), 1.0), floor(plan.planes.size(), 0.0);
  double share = kBlurShare;

  // One option: the setup with M pixels of pFar / k projected on the far plane (k = 1 aligns them
  // with its evaluation pixels; finer ones allow finer grid steps, which are whole pixels).
  auto tryOption = [&](Setup setup, int k) {
    PlanOption o;
    o.setup = setup;
    const double d = setup == Setup::B ? zFar - req.gap : req.sensorDistance;
    const double ds = pFar / k * d / (zFar - req.gap);
    auto views = [&](int n, double half) { return 2 * static_cast<int>(std::ceil(half / (n * ds) - 1e-9)) + 1; };
    auto predict = [&](int n) {
      std::vector<double> e;
      for (size_t i = 0; i < plan.planes.size(); ++i) {
        const bool aligned = setup == Setup::B && i == 0;
        const double blur = relativeRmseY(
            predictedReconstruction(truth[i], plan.planes[i].plane, kernel, n * ds, ds, d, req.gap, aligned), truth[i]);
        // The blur also smooths the truth's own noise: take out what it removes of that.
        const double gain = relativeRmseY(
            predictedReconstruction(noise[i], plan.planes[i].plane, kernel, n * ds, ds, d, req.gap, aligned), noise[i]);
        const double model = std::sqrt(std::max(0.0, blur * blur - gain * gain * truthError[i] * truthError[i]));
        e.push_back(std::max(factor[i] * model, floor[i]));
      }
      return e;
    };
    auto ok = [&](const std::vector<double>& e) {
      return std::all_of(e.begin(), e.end(), [&](double x) { return x <= share * req.accuracy; });
    };
    // n from the coarsest grid (3 views) to the finest the view limit allows; the error grows
    // with n: the largest n that meets the share of the target.
    const int nMax = std::max(1, static_cast<int>(std::floor(std::max(halfU, halfV) / ds)));
    int nMin = 1;
    while (nMin < nMax && std::max(views(nMin, halfU), views(nMin, halfV)) > req.maxViews) ++nMin;
    if (nMin > nMax || std::max(views(nMin, halfU), views(nMin, halfV)) > req.maxViews) nMin = nMax;
    std::vector<double> eMin = predict(nMin);
    int n = nMin;
    std::vector<double> pred = eMin;
    if (!ok(eMin)) {
      o.feasible = false;
      o.reason = fmt::format("{:.3g} % predicted (more than the {:.3g} % the model may take of the {:.3g} % target) at "
                             "the finest grid the {} x {} view limit allows ({} views of {:.3g} mm)",
                             100 * *std::max_element(eMin.begin(), eMin.end()), 100 * share * req.accuracy,
                             100 * req.accuracy, req.maxViews, req.maxViews,
                             std::max(views(nMin, halfU), views(nMin, halfV)), 1e3 * nMin * ds);
    } else {
      o.feasible = true;
      int lo = nMin, hi = nMax;  // ok(lo) holds
      while (lo < hi) {
        const int mid = (lo + hi + 1) / 2;
        const std::vector<double> e = predict(mid);
        if (ok(e)) {
          lo = mid;
          pred = e;
        } else {
          hi = mid - 1;
        }
      }
      n = lo;
      if (n == nMin) pred = eMin;
    }
    o.predicted = pred;
    SimulationSpec& s = o.spec;
    s.setup = setup;
    s.basis = req.basis;
    s.prefilter = req.prefilter;
    s.seed = req.seed;
    LightFieldGeometry& g = s.geometry;
    g.zS = req.gap;
    g.d = d;
    g.du = g.dv = n * ds;
    g.ds = g.dt = ds;
    g.sw = g.sh = n;
    g.Nu = views(n, halfU);
    g.Nv = views(n, halfV);
    g.W = 2 * static_cast<int>(std::ceil((d * slopeX + dualHalf * g.du + 2 * ds) / ds));
    g.H = 2 * static_cast<int>(std::ceil((d * slopeY + dualHalf * g.dv + 2 * ds) / ds));
    if (exact) {
      s.integrator = Integrator::Exact;
      s.accuracy = 0.005;
    } else if (req.prefilter == Prefilter::Pinhole) {
      s.integrator = Integrator::MonteCarlo;
      s.accuracy = 0.6 * req.accuracy;
    } else {
      // A plane's pixel sums the views whose filters pass its light (about sqrt(Nu Nv) / 8 of the
      // grid's views per axis for a lamp that fills it): the per-pixel noise averages down by that.
      s.integrator = Integrator::Forward;
      s.accuracy = std::min(0.2, 0.5 * req.accuracy * std::max(1.0, std::sqrt(static_cast<double>(g.Nu) * g.Nv) / 8));
      s.maxPhotons = int64_t{1} << 30;
    }
    const double pixelViews = static_cast<double>(g.viewCount()) * g.W * g.H;
    const int slides = req.prefilter == Prefilter::Dual ? 2 : 1;
    o.photographs = g.Nu * g.Nv * slides * req.exposures;
    o.lightFieldBytes = pixelViews * 3 * 4;
    o.cameraBytes = static_cast<double>(o.photographs) * (2.0 * g.W) * (2.0 * g.H) * 3 * 2;
    o.acquisitionSeconds = o.photographs * req.secondsPerPhoto;
    o.processingSeconds = o.photographs * (2.0 * g.W) * (2.0 * g.H) * 3.3e-8;
    const double cores = std::max(1, threadCount()) / 2.0;
    if (exact) {
      o.simulationSeconds = pixelViews * 1.4e-6 / cores;
    } else {
      // Calibrated on the Mag-Lite: 12.8 M photons for 4.8 % per view pixel over 7.3 M view pixels.
      const double photons = 12.8e6 * (pixelViews / 7.3e6) * std::pow(0.048 / s.accuracy, 2);
      o.photons = static_cast<int64_t>(std::min(photons, static_cast<double>(s.maxPhotons)));
      o.simulationSeconds = static_cast<double>(o.photons) * 1.35e-6 / cores;
    }
    // The simulation holds the views several times over (forward photons: 64-bit sums of both
    // slides, 6 x the float32 light field; the others about 3 x).
    const double memory = o.lightFieldBytes * (s.integrator == Integrator::Forward ? 7 : 3);
    if (memory > 8e9 && o.feasible) {
      o.feasible = false;
      o.reason = fmt::format("{} x {} views of {} x {} pixels: the simulation would need {:.1f} GB", g.Nu, g.Nv, g.W, g.H,
                             memory / 1e9);
    }
    return o;
  };
  // Every split k of the far pitch (the grid step is a whole number of M pixels, so k sets which
  // steps are possible); per setup the feasible option with the fewest photographs (then the least
  // simulation) is kept, or the last one tried when none is.
  auto better = [](const PlanOption& x, const PlanOption& y) {
    return x.photographs < y.photographs || (x.photographs == y.photographs && x.simulationSeconds < y.simulationSeconds);
  };
  // Chooses among the setups given (each one's entry in plan.considered replaced).
  auto choose = [&](std::vector<Setup> setups) {
    for (Setup s : setups) {
      std::optional<PlanOption> keep;
      for (int k = 1; k <= 8; ++k) {
        PlanOption o = tryOption(s, k);
        if (!keep || (o.feasible && (!keep->feasible || better(o, *keep)))) keep = o;
      }
      auto same = std::find_if(plan.considered.begin(), plan.considered.end(),
                               [&](const PlanOption& c) { return c.setup == s; });
      if (same != plan.considered.end()) *same = *keep;
      else plan.considered.push_back(*keep);
    }
    const PlanOption* best = nullptr;
    for (const PlanOption& o : plan.considered)
      if (o.feasible && std::find(setups.begin(), setups.end(), o.setup) != setups.end() && (!best || better(o, *best)))
        best = &o;
    if (!best) {
      std::string why;
      for (const PlanOption& o : plan.considered)
        why += fmt::format("{}setup {}: {}", why.empty() ? "" : "; ", setupName(o.setup), o.reason);
      fail("plan: {:.3g} % at {:.0f} mm and {:.0f} mm cannot be reached{}: {}", 100 * req.accuracy, 1e3 * zNear,
           1e3 * zFar, plan.pilots.empty() ? "" : " (with the pilot's corrections)", why);
    }
    plan.chosen = *best;
  };
  std::vector<Setup> setups;
  for (Setup s : {Setup::A, Setup::B})
    if (req.setup == "auto" || req.setup == setupName(s)) setups.push_back(s);
  choose(setups);
  // The pilot: the chosen measurement simulated with the ideal filter and no sensor noise, judged
  // on the planes. What it finds beyond the blur model (aliasing: the model averages over the
  // grid's shifts; a light field sharp in 4D but smooth on a plane, like a defocused slide, is
  // where that matters) corrects the model per plane, and the grid is chosen again, at most
  // req.pilots times. Sampling noise is in the pilot's figure (the planned photon count), so the
  // corrected prediction may take kPilotShare of the target; print, sensor noise and truncation
  // have the rest.
  for (int round = 0; round < req.pilots; ++round) {
    const auto start = std::chrono::steady_clock::now();
    SimulationSpec s = plan.chosen.spec;
    s.idealFilter = true;
    s.noise.enabled = false;
    s.noise.median5x5 = false;
    const LightField lf = simulate(lum, s);
    PilotRun run;
    run.spec = s;
    run.du = s.geometry.du;
    run.views = s.geometry.Nu * s.geometry.Nv;
    run.predicted = plan.chosen.predicted;
    bool met = true;
    for (size_t i = 0; i < plan.planes.size(); ++i) {
      const double e = relativeRmseY(project(lf, plan.planes[i].plane), truth[i]);
      const double m = std::sqrt(std::max(0.0, e * e - truthError[i] * truthError[i]));
      run.measured.push_back(m);
      met = met && m <= kPilotShare * req.accuracy;
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    plan.pilots.push_back(run);
    if (met) break;
    // Correct the model where the pilot found more than it predicts: a factor where the prediction
    // is of the error's size, a floor where it is not (a plane on M, predicted ~0).
    for (size_t i = 0; i < plan.planes.size(); ++i) {
      const double p = run.predicted[i], m = run.measured[i];
      if (p > 0.1 * req.accuracy) factor[i] = std::max(factor[i], m / p * 1.05);
      else floor[i] = std::max(floor[i], m);
    }
    share = kPilotShare;
    const Setup pinned = plan.chosen.setup;
    choose({pinned});
  }
  plan.pilotConfirmed = !plan.pilots.empty() &&
                        std::all_of(plan.pilots.back().measured.begin(), plan.pilots.back().measured.end(),
                                    [&](double m) { return m <= kPilotShare * req.accuracy; });
  return plan;
}

nlohmann::json Plan::toJson() const {
  auto option = [](const PlanOption& o) {
    const LightFieldGeometry& g = o.spec.geometry;
    nlohmann::json j = {{"setup", setupName(o.setup)},
                        {"feasible", o.feasible},
                        {"predicted", o.predicted},
                        {"views", {g.Nu, g.Nv}},
                        {"gridStep", g.du},
                        {"gap", g.zS},
                        {"d", g.d},
                        {"window", {g.W * g.ds, g.H * g.dt}},
                        {"windowPixels", {g.W, g.H}},
                        {"pixelPitch", g.ds},
                        {"windowShift", g.sw},
                        {"integrator", toString(o.spec.integrator)},
                        {"samplingAccuracy", o.spec.accuracy},
                        {"photographs", o.photographs},
                        {"lightFieldBytes", o.lightFieldBytes},
                        {"cameraBytes", o.cameraBytes},
                        {"acquisitionSeconds", o.acquisitionSeconds},
                        {"processingSeconds", o.processingSeconds},
                        {"simulationSeconds", o.simulationSeconds}};
    if (o.photons > 0) j["photons"] = o.photons;
    if (!o.feasible) j["reason"] = o.reason;
    return j;
  };
  nlohmann::json jp = nlohmann::json::array();
  for (const EvaluationPlane& e : planes)
    jp.push_back({{"name", e.name},
                      {"distance", e.plane.distance},
                      {"size", {e.plane.width, e.plane.height}},
                      {"res", {e.plane.resX, e.plane.resY}}});
  nlohmann::json jc = nlohmann::json::array();
  for (const PlanOption& o : considered) jc.push_back(option(o));
  nlohmann::json jpil = nlohmann::json::array();
  for (const PilotRun& r : pilots)
    jpil.push_back({{"gridStep", r.du}, {"views", r.views}, {"predicted", r.predicted}, {"measured", r.measured},
                    {"seconds", r.seconds}});
  return {{"luminaire", luminaire},
          {"accuracy", request.accuracy},
          {"planes", jp},
          {"beam",
           {{"u", {beam.uMin, beam.uMax}},
            {"v", {beam.vMin, beam.vMax}},
            {"slopeX", {beam.sxMin, beam.sxMax}},
            {"slopeY", {beam.syMin, beam.syMax}}}},
          {"recommended", option(chosen)},
          {"pilots", jpil},
          {"pilotConfirmed", pilotConfirmed},
          {"considered", jc}};
}

}  // namespace luxfield
