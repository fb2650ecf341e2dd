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

// The share of the target the blur model's prediction may take; the rest (in quadrature) is for
// sampling, print, truncation and what the model leaves out.
constexpr double kBlurShare = 0.7;
// The share of the target a pilot-corrected prediction may take (the pilot holds the aliasing and
// the sampling noise; print, sensor noise and truncation have the rest, in quadrature: 44 %).
constexpr double kPilotShare = 0.9;

}  // namespace

std::unique_ptr<Luminaire> makeConeBeam(double aperture, double beamFullAngle) {
  if (!(aperture > 0) || !std::isfinite(aperture))
    failParameter("aperture", "must be a positive length");
  if (!(beamFullAngle > 0) || !(beamFullAngle < kPi * 0.9))
    failParameter("beam", "must be in (0, 162deg)");
  return std::make_unique<ConeBeam>(aperture, beamFullAngle);
}

namespace {

// The planner's steps: the truths on the evaluation planes (once), one option per setup and pitch
// split (the grid, its geometry and its costs), the choice among them, and the pilots that
// correct the blur model.
class Planner {
 public:
  Planner(const Luminaire& lum, const PlanRequest& req);
  // Chooses among the setups given (each one's entry in plan.considered replaced).
  void choose(const std::vector<Setup>& setups);
  // One pilot of the chosen measurement; true when it met the target (else the model is corrected).
  bool pilot();
  Plan& plan() { return plan_; }

 private:
  PlanOption tryOption(Setup setup, int k) const;
  std::vector<double> predict(Setup setup, double d, double ds, int n) const;
  void setGeometry(PlanOption& o, double d, double ds, int n) const;
  void setCosts(PlanOption& o) const;

  const Luminaire& lum_;
  const PlanRequest& req_;
  Plan plan_;
  double zFar_ = 0, zNear_ = 0;
  std::vector<Image> truth_, noise_;
  std::vector<double> truthError_;
  BlurKernel kernel_;
  double dualHalf_ = 0.5;
  bool exact_ = false;
  double halfU_ = 0, halfV_ = 0, slopeX_ = 0, slopeY_ = 0, pFar_ = 0;
  // The pilot's corrections of the blur model per plane (1 and 0 before any pilot): its error
  // times `factor`, at least `floor`; and the share of the target the prediction may take.
  std::vector<double> factor_, floor_;
  double share_ = kBlurShare;
};

// The farthest plane a plan may judge, in lamp sizes (the larger side of the exit region).
constexpr double kMaxPlanSizes = 1000;

Planner::Planner(const Luminaire& lum, const PlanRequest& req) : lum_(lum), req_(req) {
  if (!(req.accuracy > 0) || req.accuracy >= 1)
    failParameter("accuracy", "must be in (0, 100%), got {}", req.accuracy);
  if (!(req.gap > 0)) failParameter("gap", "must be positive");
  if (req.maxViews < 3) failParameter("max views", "at least 3");
  if (req.setup != "auto" && req.setup != "A" && req.setup != "B")
    failParameter("setup", "auto, A or B, got '{}'", req.setup);
  plan_.request = req;
  plan_.luminaire = lum.name();
  zFar_ = req.zFar > 0 ? req.zFar : farPlaneDistance(lum);
  zNear_ = req.zNear > 0 ? req.zNear : zFar_ / 4;
  if (!(zNear_ < zFar_))
    failParameter("distances", "the near plane ({} m) must be before the far plane ({} m)", zNear_,
                  zFar_);
  if (!(zNear_ > req.gap))
    failParameter("distances", "the near plane ({} m) must lie beyond S (the gap, {} m)", zNear_,
                  req.gap);
  {
    // Beyond a thousand lamp sizes a plane sees the far field (`luxfield ies`), and the planes,
    // screens and grids the plan sizes from it grow without end (a far plane of 1000 m never
    // finished; 1e9 m asked for more memory than exists).
    const ExitRegion e = lum.exitRegion();
    const double size = std::max(e.xMax - e.xMin, e.yMax - e.yMin);
    if (zFar_ > kMaxPlanSizes * size)
      failParameter("distances",
                    "the far plane at {:g} m is {:.0f} lamp sizes away ({:g} mm): at most {:.0f}, "
                    "beyond which the "
                    "light is its far field (luxfield ies)",
                    zFar_, zFar_ / size, 1e3 * size, kMaxPlanSizes);
  }
  plan_.beam = beamExtent(lum, req.gap, kCoverageQuantile);
  plan_.planes = {evaluationPlane(lum, "far", zFar_, req.resX, plan_.beam, req.gap),
                  evaluationPlane(lum, "near", zNear_, req.resX, plan_.beam, req.gap)};
  for (const EvaluationPlane& e : plan_.planes) {
    GroundTruthSpec gt;
    gt.plane = e.plane;
    gt.targetRelativeRmse = 0.01;
    gt.maxPhotons = int64_t{1} << 27;
    gt.seed = req.seed + 101;
    const GroundTruthResult r = projectLuminaire(lum, gt);
    truth_.push_back(r.irradiance);
    truthError_.push_back(r.relativeRmse);
    // White noise of the truth's size: what the blur takes away from the truth's own noise.
    Image n(e.plane.resX, e.plane.resY, 1);
    Rng rng(req.seed, 0x401e);
    for (float& x : n.data()) x = static_cast<float>(rng.normal());
    noise_.push_back(std::move(n));
  }
  kernel_ = basisKernel(req.basis, req.prefilter);
  const BasisPair pair = makeBasisPair(req.basis);
  dualHalf_ = req.prefilter == Prefilter::Dual ? 0.5 * pair.dualWidthInSteps() : 0.5;
  exact_ = dynamic_cast<const SlideProjector*>(&lum) != nullptr;
  const BeamExtent& b = plan_.beam;
  halfU_ = std::max({std::abs(b.uMin), std::abs(b.uMax), 1e-4});
  halfV_ = std::max({std::abs(b.vMin), std::abs(b.vMax), 1e-4});
  // The windows hold what reaches the far plane's picture (light beyond it is truncation, which
  // the budget reports).
  // Slopes from the beam's extreme tails (5e-5 of the flux): the rays to a slide's corners through
  // the far side of a lens matter on the far plane however little flux they carry.
  const BeamExtent tails = beamExtent(lum, req.gap, 5e-5);
  slopeX_ = std::min(std::max(std::abs(tails.sxMin), std::abs(tails.sxMax)),
                     (0.5 * plan_.planes[0].plane.width + halfU_) / (zFar_ - req.gap));
  slopeY_ = std::min(std::max(std::abs(tails.syMin), std::abs(tails.syMax)),
                     (0.5 * plan_.planes[0].plane.height + halfV_) / (zFar_ - req.gap));
  pFar_ = plan_.planes[0].plane.width / plan_.planes[0].plane.resX;
  factor_.assign(plan_.planes.size(), 1.0);
  floor_.assign(plan_.planes.size(), 0.0);
}

// The blur model's error per plane for a grid step of n M pixels of ds, less what it removes of
// the truth's own noise, with the pilot's corrections.
std::vector<double> Planner::predict(Setup setup, double d, double ds, int n) const {
  std::vector<double> e;
  for (size_t i = 0; i < plan_.planes.size(); ++i) {
    const bool aligned = setup == Setup::B && i == 0;
    const double blur =
        relativeRmseY(predictedReconstruction(truth_[i], plan_.planes[i].plane, kernel_, n * ds, ds,
                                              d, req_.gap, aligned),
                      truth_[i]);
    const double gain =
        relativeRmseY(predictedReconstruction(noise_[i], plan_.planes[i].plane, kernel_, n * ds, ds,
                                              d, req_.gap, aligned),
                      noise_[i]);
    const double model =
        std::sqrt(std::max(0.0, blur * blur - gain * gain * truthError_[i] * truthError_[i]));
    e.push_back(std::max(factor_[i] * model, floor_[i]));
  }
  return e;
}

// Views per axis for a grid step of n pixels of ds covering the beam's half width.
int viewCount(int n, double ds, double half) {
  return 2 * static_cast<int>(std::ceil(half / (n * ds) - 1e-9)) + 1;
}

void Planner::setGeometry(PlanOption& o, double d, double ds, int n) const {
  SimulationSpec& s = o.spec;
  s.setup = o.setup;
  s.basis = req_.basis;
  s.prefilter = req_.prefilter;
  s.seed = req_.seed;
  LightFieldGeometry& g = s.geometry;
  g.zS = req_.gap;
  g.d = d;
  g.du = g.dv = n * ds;
  g.ds = g.dt = ds;
  g.sw = g.sh = n;
  g.Nu = viewCount(n, ds, halfU_);
  g.Nv = viewCount(n, ds, halfV_);
  g.W = 2 * static_cast<int>(std::ceil((d * slopeX_ + dualHalf_ * g.du + 2 * ds) / ds));
  g.H = 2 * static_cast<int>(std::ceil((d * slopeY_ + dualHalf_ * g.dv + 2 * ds) / ds));
  if (exact_) {
    s.integrator = Integrator::Exact;
    s.accuracy = 0.005;
  } else if (req_.prefilter == Prefilter::Pinhole) {
    s.integrator = Integrator::MonteCarlo;
    s.accuracy = 0.6 * req_.accuracy;
  } else {
    // A plane's pixel sums the views whose filters pass its light (about sqrt(Nu Nv) / 8 of the
    // grid's views per axis for a lamp that fills it): the per-pixel noise averages down by that.
    s.integrator = Integrator::Forward;
    s.accuracy = std::min(
        0.2, 0.5 * req_.accuracy * std::max(1.0, std::sqrt(static_cast<double>(g.Nu) * g.Nv) / 8));
    s.maxPhotons = int64_t{1} << 30;
  }
}

// What the option costs: photographs, bytes, acquisition, processing and simulation time; and
// whether its simulation fits in memory.
void Planner::setCosts(PlanOption& o) const {
  const SimulationSpec& s = o.spec;
  const LightFieldGeometry& g = s.geometry;
  const double pixelViews = static_cast<double>(g.viewCount()) * g.W * g.H;
  const int slides = req_.prefilter == Prefilter::Dual ? 2 : 1;
  o.photographs = g.Nu * g.Nv * slides * req_.exposures;
  o.lightFieldBytes = pixelViews * 3 * 4;
  o.cameraBytes = static_cast<double>(o.photographs) * (2.0 * g.W) * (2.0 * g.H) * 3 * 2;
  o.acquisitionSeconds = o.photographs * req_.secondsPerPhoto;
  o.processingSeconds = o.photographs * (2.0 * g.W) * (2.0 * g.H) * 3.3e-8;
  const double cores = std::max(1, threadCount()) / 2.0;
  if (exact_) {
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
    o.reason = fmt::format("{} x {} views of {} x {} pixels: the simulation would need {:.1f} GB",
                           g.Nu, g.Nv, g.W, g.H, memory / 1e9);
  }
}

// One option: the setup with M pixels of pFar / k projected on the far plane (k = 1 aligns them
// with its evaluation pixels; finer ones allow finer grid steps, which are whole pixels).
PlanOption Planner::tryOption(Setup setup, int k) const {
  PlanOption o;
  o.setup = setup;
  const double d = setup == Setup::B ? zFar_ - req_.gap : req_.sensorDistance;
  const double ds = pFar_ / k * d / (zFar_ - req_.gap);
  auto views = [&](int n) { return std::max(viewCount(n, ds, halfU_), viewCount(n, ds, halfV_)); };
  auto ok = [&](const std::vector<double>& e) {
    return std::all_of(e.begin(), e.end(), [&](double x) { return x <= share_ * req_.accuracy; });
  };
  // n from the coarsest grid (3 views) to the finest the view limit allows; the error grows
  // with n: the largest n that meets the share of the target.
  const int nMax = std::max(1, static_cast<int>(std::floor(std::max(halfU_, halfV_) / ds)));
  int nMin = 1;
  while (nMin < nMax && views(nMin) > req_.maxViews) ++nMin;
  if (nMin > nMax || views(nMin) > req_.maxViews) nMin = nMax;
  const std::vector<double> eMin = predict(setup, d, ds, nMin);
  int n = nMin;
  std::vector<double> pred = eMin;
  if (!ok(eMin)) {
    o.feasible = false;
    o.reason = fmt::format(
        "{:.3g} % predicted (more than the {:.3g} % the model may take of the {:.3g} % target) at "
        "the finest grid the {} x {} view limit allows ({} views of {:.3g} mm)",
        100 * *std::max_element(eMin.begin(), eMin.end()), 100 * share_ * req_.accuracy,
        100 * req_.accuracy, req_.maxViews, req_.maxViews, views(nMin), 1e3 * nMin * ds);
  } else {
    o.feasible = true;
    int lo = nMin, hi = nMax;  // ok(lo) holds
    while (lo < hi) {
      const int mid = (lo + hi + 1) / 2;
      const std::vector<double> e = predict(setup, d, ds, mid);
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
  setGeometry(o, d, ds, n);
  setCosts(o);
  return o;
}

// Every split k of the far pitch (the grid step is a whole number of M pixels, so k sets which
// steps are possible); per setup the feasible option with the fewest photographs (then the least
// simulation) is kept, or the last one tried when none is.
bool better(const PlanOption& x, const PlanOption& y) {
  return x.photographs < y.photographs ||
         (x.photographs == y.photographs && x.simulationSeconds < y.simulationSeconds);
}

void Planner::choose(const std::vector<Setup>& setups) {
  for (Setup s : setups) {
    std::optional<PlanOption> keep;
    for (int k = 1; k <= 8; ++k) {
      PlanOption o = tryOption(s, k);
      if (!keep || (o.feasible && (!keep->feasible || better(o, *keep)))) keep = o;
    }
    auto same = std::find_if(plan_.considered.begin(), plan_.considered.end(),
                             [&](const PlanOption& c) { return c.setup == s; });
    if (same != plan_.considered.end())
      *same = *keep;
    else
      plan_.considered.push_back(*keep);
  }
  const PlanOption* best = nullptr;
  for (const PlanOption& o : plan_.considered)
    if (o.feasible && std::find(setups.begin(), setups.end(), o.setup) != setups.end() &&
        (!best || better(o, *best)))
      best = &o;
  if (!best) {
    std::string why;
    for (const PlanOption& o : plan_.considered) {
      // A setup not chosen again after the pilots keeps its blur model's verdict: the pilots'
      // corrections belong to the setup they simulated.
      const std::string reason =
          o.feasible
              ? fmt::format(
                    "{:.3g} % predicted by the blur model alone, not piloted (plan setup {} alone)",
                    100 * *std::max_element(o.predicted.begin(), o.predicted.end()),
                    toString(o.setup))
              : o.reason;
      why += fmt::format("{}setup {}: {}", why.empty() ? "" : "; ", toString(o.setup), reason);
    }
    fail("plan: {:.3g} % at {:.0f} mm and {:.0f} mm cannot be reached{}: {}", 100 * req_.accuracy,
         1e3 * zNear_, 1e3 * zFar_, plan_.pilots.empty() ? "" : " (with the pilot's corrections)",
         why);
  }
  plan_.chosen = *best;
}

// The pilot: the chosen measurement simulated with the ideal filter and no sensor noise, judged on
// the planes. What it finds beyond the blur model (aliasing: the model averages over the grid's
// shifts; a light field sharp in 4D but smooth on a plane, like a defocused slide, is where that
// matters) corrects the model per plane, and the grid is chosen again. Sampling noise is in the
// pilot's figure (the planned photon count), so the corrected prediction may take kPilotShare of
// the target; print, sensor noise and truncation have the rest.
bool Planner::pilot() {
  const auto start = std::chrono::steady_clock::now();
  SimulationSpec s = plan_.chosen.spec;
  s.idealFilter = true;
  s.noise.enabled = false;
  s.noise.median5x5 = false;
  const LightField lf = simulate(lum_, s);
  PilotRun run;
  run.spec = s;
  run.du = s.geometry.du;
  run.views = s.geometry.Nu * s.geometry.Nv;
  run.predicted = plan_.chosen.predicted;
  bool met = true;
  for (size_t i = 0; i < plan_.planes.size(); ++i) {
    const double e = relativeRmseY(project(lf, plan_.planes[i].plane), truth_[i]);
    const double m = std::sqrt(std::max(0.0, e * e - truthError_[i] * truthError_[i]));
    run.measured.push_back(m);
    met = met && m <= kPilotShare * req_.accuracy;
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  plan_.pilots.push_back(run);
  if (met) return true;
  // Correct the model where the pilot found more than it predicts (correctModel). A later pilot's
  // ratio multiplies the earlier ones' factor: taking the larger of the two instead would leave a
  // second pilot's finding unused (the LED flashlight's plan for 5 % would keep the grid its
  // second pilot had just measured at 5.99 %).
  for (size_t i = 0; i < plan_.planes.size(); ++i) {
    const ModelCorrection c =
        correctModel({factor_[i], floor_[i]}, run.predicted[i], run.measured[i], req_.accuracy);
    factor_[i] = c.factor;
    floor_[i] = c.floor;
  }
  share_ = kPilotShare;
  choose({plan_.chosen.setup});
  return false;
}

}  // namespace

ModelCorrection correctModel(ModelCorrection c, double predicted, double measured,
                             double accuracy) {
  if (predicted > 0.1 * accuracy && predicted > c.floor)
    c.factor *= std::max(1.0, measured / predicted * 1.05);
  else
    c.floor = std::max(c.floor, measured);
  return c;
}

Plan planMeasurement(const Luminaire& lum, const PlanRequest& req) {
  Planner planner(lum, req);
  std::vector<Setup> setups;
  for (Setup s : {Setup::A, Setup::B})
    if (req.setup == "auto" || req.setup == toString(s)) setups.push_back(s);
  planner.choose(setups);
  for (int round = 0; round < req.pilots; ++round)
    if (planner.pilot()) break;
  Plan& plan = planner.plan();
  plan.pilotConfirmed =
      !plan.pilots.empty() &&
      std::all_of(plan.pilots.back().measured.begin(), plan.pilots.back().measured.end(),
                  [&](double m) { return m <= kPilotShare * req.accuracy; });
  return std::move(plan);
}

nlohmann::json Plan::toJson() const {
  auto option = [](const PlanOption& o) {
    const LightFieldGeometry& g = o.spec.geometry;
    nlohmann::json j = {{"setup", toString(o.setup)},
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
    jpil.push_back({{"gridStep", r.du},
                    {"views", r.views},
                    {"predicted", r.predicted},
                    {"measured", r.measured},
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
