// luxfield demo --out out/: the whole pipeline on built-in defaults, and out/report.html.
//
// Print-ready filters -> simulated acquisition of the slide projector and the Mag-Lite (setup
// A with the dual, box and pinhole prefilters; setup B; a camera-simulator capture processed
// back) -> exact and approximate reconstruction -> projections beside the ground truth with
// error maps -> importance table, emission, sampling histograms -> TM-25 and IES export, near
// against far field -> the showcase (scenes/showcase/: each measured lamp rendered with photon
// maps beside its own far field).
// Every stage reports its time; --quick shrinks every size (the report test uses it).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/plan.h"
#include "luxfield/acquire/rays.h"
#include "luxfield/acquire/setup.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/lightfield/nonnegative.h"
#include "luxfield/image/io.h"
#include "luxfield/image/plot.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/photometry/export.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/acquire/camerasim.h"
#include "luxfield/process/capture.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/render/seeds.h"
#include "luxfield/image/metrics.h"
#include "luxfield/image/tonemap.h"
#include "luxfield/util/json.h"
#include "showcase_scenes.h"
#include "luxfield/sampling/chisquare.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/rng.h"
#include "luxfield/util/units.h"
#include "report.h"

namespace luxfield::cli {
namespace {

struct DemoArgs {
  std::string out = "out";
  bool quick = false;
};

// All views of a light field side by side (view (0, 0) bottom-left), one tone scale.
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

// Setup B: the filter (grid step du) in a board, a screen window of `window` metres at W x W
// pixels, d behind S, the luminaire 20 mm in front; optionally with sensor noise and the median.
SimulationSpec setupB(double d, int views, double du, int W, double window, int maxSamples, bool noisy, uint64_t seed) {
  SimulationSpec b = setupSimulation({.setup = Setup::B, .viewsU = views, .viewsV = views, .spacing = du, .gap = 0.02,
                                      .distance = d, .windowWidth = window, .windowHeight = window, .resX = W, .resY = W});
  b.maxSamplesPerPixel = maxSamples;
  b.accuracy = 0.01;  // as setup A's runs (the noise is larger still)
  b.noise.enabled = noisy;
  b.noise.median5x5 = noisy;
  b.seed = seed;
  return b;
}

std::string fmtSeconds(double s) { return s < 10 ? fmt::format("{:.2f} s", s) : fmt::format("{:.0f} s", s); }

class Demo {
 public:
  Demo(fs::path out, bool quick) : out_(std::move(out)), quick_(quick), report_("luxfield: accurate light source acquisition and rendering") {}

  // A timed stage; `paper` is the paper's figure for the same step, where it has one.
  void stage(const std::string& what, const std::string& paper, const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timings_.push_back({what, fmtSeconds(s), paper});
    total_ += s;
    if (!quiet()) std::printf("  %-62s %8.2f s\n", what.c_str(), s);
  }

  int q(int full, int small) const { return quick_ ? small : full; }
  const fs::path& out() const { return out_; }
  Report& report() { return report_; }

  void run();

 private:
  void bases();
  void projector();
  void maglite();
  void accurate();
  void convergence();
  void capture();
  bool ownCaptureFolder() const;
  void sampling();
  void nearFar();
  void rayFile();
  void renders();

  struct PrefilterRun {
    std::string name;  // dual_8mm, box, pinhole
    LightField lf;
  };
  LightField simulateSetupA(const Luminaire& lum, const std::string& basis, Prefilter pre, double dualWidth,
                            double sensor, int res, int views);
  // Truth, reconstructions and error maps on one plane; returns the errors in order.
  std::vector<double> compareOnPlane(const std::string& prefix, const Luminaire& lum, const ProjectionSpec& plane,
                                     const std::vector<std::pair<std::string, const LightField*>>& lfs,
                                     const std::string& label, double truthAccuracy = 0);

  fs::path out_;
  bool quick_;
  Report report_;
  std::vector<std::vector<std::string>> timings_;
  double total_ = 0;
  std::vector<std::vector<std::string>> errorRows_;
  std::unique_ptr<LightField> magliteA_;
  std::unique_ptr<LightField> magliteAccurate_;  // the planned measurement (accurate())
  // The non-negative fields every consumer reads (docs/METHOD.md section 3.1), made when first needed.
  std::unique_ptr<LightField> magliteANonNegative_, magliteAccurateNonNegative_;
  const LightField& magliteANonNegative() {
    if (!magliteANonNegative_) magliteANonNegative_ = std::make_unique<LightField>(makeNonNegative(*magliteA_));
    return *magliteANonNegative_;
  }
  const LightField& magliteAccurateNonNegative() {
    if (!magliteAccurateNonNegative_)
      magliteAccurateNonNegative_ = std::make_unique<LightField>(makeNonNegative(*magliteAccurate_));
    return *magliteAccurateNonNegative_;
  }
  void oneAnswer();
};

LightField Demo::simulateSetupA(const Luminaire& lum, const std::string& basis, Prefilter pre, double dualWidth,
                                double sensor, int res, int views) {
  // The grid step of the bellq dual of this width, whatever basis is simulated: the same views for
  // every basis compared.
  SimulationSpec sim = setupSimulation({.setup = Setup::A, .viewsU = views, .viewsV = views,
                                        .spacing = dualWidth / makeBasisPair("bellq").dualWidthInSteps(), .gap = 0.02,
                                        .distance = 0.035, .windowWidth = sensor, .windowHeight = sensor, .resX = res, .resY = res});
  sim.basis = basis;
  sim.prefilter = pre;
  sim.accuracy = 0.01;
  sim.maxSamplesPerPixel = q(128, 32);
  return simulate(lum, sim);
}

std::vector<double> Demo::compareOnPlane(const std::string& prefix, const Luminaire& lum, const ProjectionSpec& plane,
                                         const std::vector<std::pair<std::string, const LightField*>>& lfs,
                                         const std::string& label, double truthAccuracy) {
  GroundTruthSpec gt;
  gt.plane = plane;
  gt.targetRelativeRmse = truthAccuracy > 0 ? truthAccuracy : quick_ ? 0.05 : 0.015;
  gt.maxPhotons = int64_t{1} << (quick_ ? 24 : 28);
  const Image truth = projectLuminaire(lum, gt).irradiance;
  const double scale = toneMapScale(truth);
  writeExr(out_ / (prefix + "_truth.exr"), truth);
  writeToneMapped(out_ / (prefix + "_truth.png"), truth, scale);
  std::vector<Report::Picture> pics{{prefix + "_truth.png", "ground truth"}}, errs;
  std::vector<double> e;
  // A strip of the truth and every reconstruction, for documents (prefix_row.png).
  const int gap = 4;
  Image row(static_cast<int>(lfs.size() + 1) * (truth.width() + gap) - gap, truth.height(), 3, 1.0f);
  auto paste = [&](const Image& img, size_t slot) {
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        for (int c = 0; c < 3; ++c)
          row.at(static_cast<int>(slot) * (truth.width() + gap) + x, y, c) = static_cast<float>(scale * img.at(x, y, c));
  };
  paste(truth, 0);
  for (const auto& [name, lf] : lfs) {
    const Image img = project(*lf, plane);
    paste(img, pics.size());
    writeExr(out_ / fmt::format("{}_{}.exr", prefix, name), img);
    writeToneMapped(out_ / fmt::format("{}_{}.png", prefix, name), img, scale);
    writePng(out_ / fmt::format("{}_{}_error.png", prefix, name), errorMap(img, truth), {.bitDepth = 8});
    e.push_back(relativeRmseY(img, truth));
    pics.push_back({fmt::format("{}_{}.png", prefix, name), fmt::format("{}: {:.3f}", name, e.back())});
    errs.push_back({fmt::format("{}_{}_error.png", prefix, name), fmt::format("{} error", name)});
  }
  writePng(out_ / (prefix + "_row.png"), row, {.bitDepth = 8, .srgbEncode = true});
  report_.figure(pics, htmlEscape(label) + ": reconstructions (exact, Eq. 8) beside the ground truth, one tone "
                                           "scale; the number is the relative RMSE of the luminance.", 200);
  report_.figure(errs, "Error maps |Y - Y<sub>truth</sub>| / max Y<sub>truth</sub>, black (0) to white (25 %).", 200);
  return e;
}

void Demo::bases() {
  report_.section("bases", "1. Bases, duals and printable filters",
                  "The light field is measured by projecting it optically into a finite basis: each view "
                  "photographs the lamp through a printed <em>dual</em> filter. The C<sup>1</sup> piecewise-quadratic "
                  "basis (bellq) and its dual, computed numerically for any basis (docs/BASES.md), are the "
                  "paper's Figure 4. A dual has negative lobes, so it is printed as a positive and a negative slide "
                  "photographed separately and subtracted with their scale factors.");
  for (const std::string& name : basisNames())
    stage(fmt::format("basis {}: dual and plots", name), "", [&] {
      const BasisPair pair = makeBasisPair(name);
      writeBasisPlot(pair, (out_ / fmt::format("basis_{}.svg", name)).string());
      writeBasisPlot(pair, (out_ / fmt::format("basis_{}.png", name)).string());
    });
  report_.figure({{"basis_bellq.svg", "bellq and its dual (Fig. 4)"}, {"basis_hat.svg", "hat and its dual"}},
                 "Basis functions (blue) and their duals (red), in grid units.", 420);
  FilterSlides slides;
  stage("bellq filter slides, 30 mm at 1016 dpi (filters/)", "", [&] {
    FiltersArgs f;
    f.out = (out_ / "filters").string();
    slides = writeFilters(f);
  });
  stage("the same on 1:50000 film (filters_film/)", "", [&] {
    FiltersArgs f;
    f.out = (out_ / "filters_film").string();
    f.filmRange = "1:50000";
    writeFilters(f);
  });
  report_.figure({{"filters/dual_positive.png", "positive slide"}, {"filters/dual_negative.png", "negative slide"}},
                 fmt::format("The print-ready slides of a 30 mm bellq dual at 1016 dpi ({0} x {0} pixels, 16-bit, "
                             "with the print resolution in the file): E = {1:.4f} E<sub>+</sub> - {2:.4f} "
                             "E<sub>-</sub>. <code>filters/filters.json</code> has the scale factors and the error "
                             "analysis of the printed result.",
                             slides.side, slides.scalePositive, slides.scaleNegative),
                 260);
}

void Demo::projector() {
  report_.section("projector", "2. The slide projector: prefiltering against point sampling",
                  "A virtual slide projector (a reduced one: 10 mm aperture, so a 9 x 9 view grid covers it) "
                  "measured in setup A with the paper's dual filter and bellq basis, an open square aperture (box, "
                  "the low-pass filter of Levoy-Hanrahan and Halle) and a point aperture (pinhole, classical "
                  "near-field photometry), both reconstructed quadrilinearly (hat), at equal view counts; and a "
                  "wider dual filter, which blurs more (the paper's 20 mm against 30 mm observation); and the dual "
                  "filter in setup B (a screen 10 cm behind the filter, photographed; sensor noise and the 5 x 5 "
                  "median).");
  const auto lum = makeLuminaire("slide-projector", {{"aperture", "10mm"}});
  const int views = q(9, 5), res = q(80, 40);
  std::vector<PrefilterRun> runs;
  for (auto [name, basis, pre, width] :
       {std::tuple{"dual_8mm", "bellq", Prefilter::Dual, 8e-3}, std::tuple{"box", "hat", Prefilter::Box, 8e-3},
        std::tuple{"pinhole", "hat", Prefilter::Pinhole, 8e-3}, std::tuple{"dual_12mm", "bellq", Prefilter::Dual, 12e-3}})
    stage(fmt::format("projector: simulate setup A, {}, {}x{} views", name, views, views), "", [&] {
      runs.push_back({name, simulateSetupA(*lum, basis, pre, width, 20e-3, res, views)});
    });
  {
    // Setup B: the filter in a board, a screen 10 cm behind it photographed by a calibrated
    // camera, with sensor noise and the 5 x 5 median.
    const SimulationSpec b = setupB(0.1, views, 8e-3 / 4, q(80, 40), 0.08, q(128, 32), true, 5);
    stage(fmt::format("projector: simulate setup B, noise, 5x5 median, {}x{} views", views, views), "", [&] {
      runs.push_back({"setupB", simulate(*lum, b)});
    });
  }
  writeLightField(out_ / "projector.lf.exr", runs[0].lf);
  // Fig. 6: from the lens to the focus plane.
  stage("projector: projections from the lens to the focus plane (Fig. 6)", "", [&] {
    std::vector<Report::Picture> pics;
    for (double z : {0.03, 0.06, 0.125, 0.25, 0.5, 1.0}) {
      ProjectionSpec p;
      p.distance = z;
      p.width = std::max(0.04, 0.6 * z);
      p.height = p.width * 2 / 3;
      p.resX = q(180, 90);
      p.resY = q(120, 60);
      const Image img = project(runs[0].lf, p);
      const std::string name = fmt::format("projector_sequence_{:04.0f}mm.png", z * 1e3);
      writeToneMapped(out_ / name, img, toneMapScale(img));
      pics.push_back({name, fmt::format("{:.0f} mm ({:.2f} m wide)", z * 1e3, p.width)});
    }
    report_.figure(pics, "Projections of the measured light field onto planes from just past the lens to the "
                         "focus plane at 1 m (each tone-mapped on its own): the slide comes into focus only at "
                         "the far end, the directional structure a far-field diagram cannot hold.", 180);
  });
  std::vector<std::pair<std::string, const LightField*>> lfs;
  for (const PrefilterRun& r : runs) lfs.push_back({r.name, &r.lf});
  for (auto [label, z, w, h] : {std::tuple{"focus plane, 1 m", 1.0, 0.6, 0.4}, std::tuple{"a quarter: 250 mm", 0.25, 0.16, 0.11}}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = w;
    p.height = h;
    p.resX = q(150, 60);
    p.resY = q(100, 40);
    std::vector<double> e;
    stage(fmt::format("projector: truth and reconstructions at {:.0f} mm", z * 1e3), "", [&] {
      e = compareOnPlane(fmt::format("projector_{:04.0f}mm", z * 1e3), *lum, p, lfs, std::string("projector, ") + label);
    });
    for (size_t i = 0; i < runs.size(); ++i)
      errorRows_.push_back({"projector", label, runs[i].name == "setupB" ? "dual_8mm (setup B)" : runs[i].name,
                            fmt::format("{}x{}", views, views), fmt::format("{:.3f}", e[i])});
  }
}

void Demo::maglite() {
  report_.section("maglite", "3. The Mag-Lite: setups A and B, exact and approximate reconstruction",
                  "A virtual Mag-Lite (parabolic reflector, filament 0.8 mm off focus: the dark ring in the centre "
                  "of its beam) measured in setup A (camera with the filter as lens) with the three prefilters, "
                  "and in setup B (the filter in a board, a Lambertian screen photographed by a calibrated camera; "
                  "sensor noise and the paper's 5 x 5 median filter), then reconstructed exactly (Eq. 8) and "
                  "approximately (Eq. 16).");
  const auto lum = makeLuminaire("maglite");
  const int views = q(9, 5), res = q(80, 40);
  std::vector<PrefilterRun> runs;
  for (auto [name, basis, pre] : {std::tuple{"dual", "bellq", Prefilter::Dual}, std::tuple{"box", "hat", Prefilter::Box},
                                  std::tuple{"pinhole", "hat", Prefilter::Pinhole}})
    stage(fmt::format("maglite: simulate setup A, {}, {}x{} views", name, views, views), "", [&] {
      runs.push_back({name, simulateSetupA(*lum, basis, pre, 12e-3, 40e-3, res, views)});
    });
  magliteA_ = std::make_unique<LightField>(runs[0].lf);
  writeLightField(out_ / "maglite.lf.exr", runs[0].lf);
  stage("maglite: mosaic of the measured views", "", [&] {
    const Image m = viewMosaic(runs[0].lf, 2);
    writeToneMapped(out_ / "maglite_views.png", m, toneMapScale(m));
  });
  report_.figure({{"maglite_views.png", "setup A, dual filter: every view"}},
                 fmt::format("The {0} x {0} measured views E<sub>mn</sub> on M (view (0, 0) bottom left; "
                             "positive-minus-negative combinations, clamped at 0 for display). Each is the lamp "
                             "seen through one filter position; the window moves with the filter.", views),
                 q(640, 320));
  // The paper's "Mag-Lite Medium": 7 x 7 views, 20 mm dual.
  const SimulationSpec b = setupB(0.2, q(7, 5), 20e-3 / 4, q(40, 20), 0.1, q(128, 32), true, 3);
  const LightFieldGeometry& g = b.geometry;
  stage(fmt::format("maglite: simulate setup B, noise, 5x5 median, {}x{} views", g.Nu, g.Nv), "", [&] {
    runs.push_back({"setupB", simulate(*lum, b)});
  });
  std::vector<std::pair<std::string, const LightField*>> lfs;
  for (const PrefilterRun& r : runs) lfs.push_back({r.name, &r.lf});
  for (auto [label, z, w] : {std::tuple{"75 cm", 0.75, 1.2}, std::tuple{"a quarter: 187.5 mm", 0.1875, 0.3}}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = p.height = w;
    p.resX = p.resY = q(128, 48);
    std::vector<double> e;
    stage(fmt::format("maglite: truth and reconstructions at {:.1f} mm", z * 1e3), "", [&] {
      e = compareOnPlane(fmt::format("maglite_{:04.0f}mm", z * 1e3), *lum, p, lfs, std::string("Mag-Lite, ") + label);
    });
    for (size_t i = 0; i < runs.size(); ++i)
      errorRows_.push_back({"maglite", label, runs[i].name == "setupB" ? "dual (setup B)" : runs[i].name,
                            fmt::format("{}x{}", runs[i].lf.geometry().Nu, runs[i].lf.geometry().Nv), fmt::format("{:.3f}", e[i])});
  }
  // Exact against approximate reconstruction.
  stage("maglite: approximate reconstruction (Eq. 16) at 75 cm", "", [&] {
    ProjectionSpec p;
    p.distance = 0.75;
    p.width = p.height = 1.2;
    p.resX = p.resY = q(128, 48);
    const Image exact = project(runs[0].lf, p);
    p.method = Reconstruction::Approximate;
    const Image approx = project(runs[0].lf, p);
    const Image truth = readExr(out_ / "maglite_0750mm_truth.exr");
    const double scale = toneMapScale(truth);
    writeToneMapped(out_ / "maglite_0750mm_approx.png", approx, scale);
    report_.figure({{"maglite_0750mm_truth.png", "ground truth"},
                    {"maglite_0750mm_dual.png", fmt::format("exact: {:.3f}", relativeRmseY(exact, truth))},
                    {"maglite_0750mm_approx.png", fmt::format("approximate: {:.3f}", relativeRmseY(approx, truth))}},
                   fmt::format("Exact (Eq. 8) against approximate (Eq. 16: the measured views taken as the "
                               "coefficients, deconvolved) reconstruction at 75 cm; they differ by {:.3f} (relative "
                               "RMSE).", relativeRmseY(approx, exact)),
                   200);
  });
}


// Planned measurements: `luxfield plan` for 3 % on the far and near planes, the simulation it
// recommends, and the result beside the truth.
void Demo::accurate() {
  report_.section("accurate", "4. Planned measurements that reach 3 %",
                  "The reduced configurations above illustrate the prefilters; they are far from accurate. Here "
                  "<code>luxfield plan</code> chooses the measurement for a target of 3 % relative RMSE of the "
                  "luminance on the far plane (the projector's focus plane, 75 cm for the Mag-Lite) and a quarter of "
                  "it (judged against a 0.7 % truth): setup B with the screen on the far plane (there the reconstruction is the truth averaged over "
                  "the screen's pixels), screen pixels of the far plane's evaluation pitch, and the coarsest grid "
                  "step whose blur on the near plane, predicted from the model's own truth, stays within 70 % of the "
                  "target; a pilot simulation of that choice (ideal filter, no sensor noise) corrects the prediction "
                  "where it finds more (aliasing) and the grid is chosen again (docs/ACCURACY.md). The full projector (50 mm aperture) and the Mag-Lite, each simulated "
                  "as planned, are shown beside the truth.");
  const double target = quick_ ? 0.15 : 0.03;
  std::vector<std::vector<std::string>> rows;
  for (auto [name, res] : {std::pair{"slide-projector", q(300, 40)}, std::pair{"maglite", q(150, 32)}}) {
    const auto lum = makeLuminaire(name);
    PlanRequest req;
    req.accuracy = target;
    req.resX = res;
    req.maxViews = q(65, 17);
    req.pilots = 1;  // one pilot checks the blur model by simulation and corrects it; the measurement below verifies
    Plan plan;
    stage(fmt::format("{}: plan for {:.0f} %", name, 100 * target), "", [&] { plan = planMeasurement(*lum, req); });
    if (quick_) {  // the quick report only shows the way: ideal filters, a looser integral
      plan.chosen.spec.idealFilter = true;
      plan.chosen.spec.accuracy = std::max(plan.chosen.spec.accuracy, 0.05);
    }
    const LightFieldGeometry& g = plan.chosen.spec.geometry;
    SimulationReport rep;
    std::unique_ptr<LightField> lf;
    stage(fmt::format("{}: simulate the plan, setup {}, {}x{} views of {}x{}", name, toString(plan.chosen.setup), g.Nu, g.Nv, g.W, g.H), "",
          [&] { lf = std::make_unique<LightField>(simulate(*lum, plan.chosen.spec, &rep)); });
    const double truncation = truncatedFlux(*lum, g, plan.chosen.spec.basis, plan.chosen.spec.prefilter);
    const std::string short_ = std::string(name) == "maglite" ? "maglite" : "projector";
    writeLightField(out_ / (short_ + "_planned.lf.exr"), *lf);
    for (const EvaluationPlane& e : plan.planes) {
      std::vector<double> err;
      stage(fmt::format("{}: planned measurement against the truth at {:.0f} mm", name, e.plane.distance * 1e3), "", [&] {
        err = compareOnPlane(fmt::format("{}_planned_{:04.0f}mm", short_, e.plane.distance * 1e3), *lum, e.plane,
                             {{"planned", lf.get()}},
                             fmt::format("{}, planned measurement, {} plane {:.0f} mm ({} x {} px)", name, e.name,
                                         e.plane.distance * 1e3, e.plane.resX, e.plane.resY),
                             quick_ ? 0.05 : 0.007);
      });
      const size_t i = &e == &plan.planes[0] ? 0 : 1;
      rows.push_back({name, fmt::format("{} {:.0f} mm", e.name, e.plane.distance * 1e3),
                      fmt::format("setup {}, {}x{} views, {} mm step, {}x{} px of {:.2f} mm, d = {:.0f} mm", toString(plan.chosen.setup),
                                  g.Nu, g.Nv, fmt::format("{:.2f}", g.du * 1e3), g.W, g.H, g.ds * 1e3, g.d * 1e3),
                      fmt::format("{:.2f} %", 100 * plan.chosen.predicted[i]),
                      plan.pilotConfirmed ? fmt::format("{:.2f} %", 100 * plan.pilots.back().measured[i]) : std::string("-"),
                      fmt::format("{:.2f} %", 100 * err[0]), err[0] <= target ? "met" : "MISSED",
                      fmt::format("{:.1f} %", 100 * truncation)});
      errorRows_.push_back({name, fmt::format("{} {:.0f} mm", e.name, e.plane.distance * 1e3), "dual (planned, setup B)",
                            fmt::format("{}x{}", g.Nu, g.Nv), fmt::format("{:.3f}", err[0])});
    }
    if (std::string(name) == "maglite") magliteAccurate_ = std::move(lf);
  }
  report_.table({"luminaire", "plane", "planned measurement", "predicted", "pilot (ideal filter)", "measured vs truth",
                 fmt::format("{:.0f} %", 100 * target), "flux outside the windows"},
                rows);
}

// A small convergence study (luxfield study convergence; the full one: scripts/convergence.sh).
void Demo::convergence() {
  report_.section("convergence", "5. Convergence",
                  "The error against the view grid N x N (filter width chosen so the views cover the lamp), setup B "
                  "with the screen on the far plane, for the dual, box and pinhole prefilters, on the far plane and a "
                  "quarter of it; the rate is the fitted slope of log error against log N. The full study over "
                  "every virtual luminaire and both setups is in docs/RESULTS.md (<code>scripts/convergence.sh</code>).");
  ConvergenceOptions o;
  o.luminaires = {"slide-projector", "maglite"};
  o.setups = {"B"};
  o.prefilters = {"dual", "box", "pinhole"};
  o.levels = quick_ ? std::vector<int>{3, 5} : std::vector<int>{3, 5, 9, 17};
  o.resolution = q(48, 24);
  o.truthAccuracy = quick_ ? 0.05 : 0.01;
  o.maxCost = quick_ ? 2e6 : 6e7;
  ConvergenceResult r;
  stage("convergence study (convergence/)", "", [&] { r = runConvergenceStudy(o); });
  writeConvergence(o, r, out_ / "convergence");
  std::vector<Report::Picture> pics;
  for (const std::string& l : o.luminaires)
    for (const char* plane : {"far", "near"})
      pics.push_back({fmt::format("convergence/convergence_{}_B_{}.svg", l, plane), fmt::format("{}, {} plane", l, plane)});
  report_.figure(pics, "Relative RMSE of the luminance against the views per axis (log-log), per prefilter with its fitted rate.", 420);
}

// out/capture may be replaced only when it is a capture this demo wrote; checked before any work.
bool Demo::ownCaptureFolder() const {
  const fs::path dir = out_ / "capture";
  if (!fs::exists(dir)) return false;
  bool ours = false;
  try {
    ours = parseJsonText(readTextFile(dir / "capture.json"), (dir / "capture.json").string()).contains("simulated");
  } catch (const std::exception&) {
  }
  if (!ours) fail("demo: {} exists and is not a capture the demo wrote; move it away", dir.string());
  return true;
}

void Demo::capture() {
  report_.section("capture", "6. From photographs: a capture folder processed back",
                  "What a lab would have on disk: the camera simulator photographs every slide of a small setup-B "
                  "measurement of the Mag-Lite as 8-bit brackets through a nonlinear camera response, with shot "
                  "and read noise, dark current and dark frames, seen by an oblique camera with a shift lens and "
                  "radial distortion; <code>luxfield process</code> recovers the response (Debevec-Malik), merges "
                  "the brackets, rectifies the screen and assembles the light field (docs/CAPTURE.md).");
  const auto lum = makeLuminaire("maglite");
  // One or two pixels per grid step.
  const SimulationSpec b = setupB(0.1, 5, 2e-3, q(24, 12), q(48, 12) * 1e-3, q(64, 16), false, 1);
  const LightFieldGeometry& g = b.geometry;
  CameraSimSpec cam;
  cam.width = cam.height = q(600, 240);
  cam.oversample = 1;
  const fs::path dir = out_ / "capture";
  if (ownCaptureFolder()) fs::remove_all(dir);  // the demo's own capture from an earlier run
  CameraSimReport cr;
  stage(fmt::format("capture: camera simulator, setup B, {} images", g.Nu * g.Nv * 2 * cam.exposures), "", [&] {
    writeSimulatedCapture(*lum, b, cam, dir, &cr);
  });
  ProcessReport pr;
  std::unique_ptr<LightField> processed;
  stage("capture: luxfield process (HDR, rectification, assembly)", "1-2 min per view by hand", [&] {
    processed = std::make_unique<LightField>(processCapture(readCapture(dir), {}, &pr));
    writeLightField(out_ / "capture.lf.exr", *processed);
  });
  const LightField direct = simulate(*lum, b);
  double num = 0, den = 0;
  const std::vector<float> a = processed->viewData(), d = direct.viewData();
  for (size_t i = 0; i < a.size(); ++i) {
    num += (static_cast<double>(a[i]) - d[i]) * (static_cast<double>(a[i]) - d[i]);
    den += static_cast<double>(d[i]) * d[i];
  }
  // The camera image of the centre view's positive slide, as a lab would see it.
  const CaptureSpec spec = readCapture(dir);
  std::string centre;
  for (const CaptureShot& s : spec.shots)
    if (s.m == 2 && s.n == 2 && s.slide == "positive") centre = (fs::path("capture") / s.exposures[1].file).string();
  report_.figure({{"capture/calibration.png", "calibration target (reference points)"},
                  {centre, "view [2, 2], positive slide, middle exposure"}},
                 fmt::format("Two of the capture's {} camera images ({} x {} pixels, 8-bit). The processed light "
                             "field differs from the direct simulation of the same measurement by {:.2f} % "
                             "(relative L2 of the views); the homography's residual is {:.3f} px; flux {:.4g} "
                             "against {:.4g} W.",
                             cr.images, cam.width, cam.height, 100 * std::sqrt(num / den), pr.homographyRmsPixels,
                             processed->totalFlux()[1], direct.totalFlux()[1]),
                 300);
}

void Demo::sampling() {
  report_.section("sampling", "7. Importance sampling and export",
                  "The 4D cell table (one S interval between filter centres times one pixel of M; probabilities "
                  "integrated from the basis) makes a photon in constant time from 4 random numbers. The "
                  "histograms compare sampled photon positions on S with the density the table claims; the "
                  "chi-square test pools bins below 5 expected counts.");
  const LightField& lf = magliteANonNegative();
  std::unique_ptr<EmissionSampler> sampler;
  stage("maglite: emission table (maglite.lf.exr.sampler)", "2 min (32x32x128x128 table, 1 GHz Pentium III)", [&] {
    sampler = std::make_unique<EmissionSampler>(EmissionSampler::open(lf, defaultTablePath(out_ / "maglite.lf.exr"), {}));
  });
  const int N = q(1000000, 100000);
  stage(fmt::format("maglite: {} photons to a TM-25 ray file (maglite.tm25)", N), "4 s per 40,000 photons", [&] {
    writeTm25(out_ / "maglite.tm25", emitRays(*sampler, {.count = static_cast<uint64_t>(N), .seed = 1, .source = "maglite.lf.exr"}));
  });
  const Color flux = lf.totalFlux();
  const double fluxY = luminance(flux[0], flux[1], flux[2]);
  stage("maglite: far field as IES LM-63-2019 (maglite.ies)", "", [&] {
    // Scaled so that its luminous flux in lm is numerically the light field's Y flux in W: the
    // far and near fields then compare in the same numbers (section 6).
    writeIes(out_ / "maglite.ies", farFieldIes(*sampler, {.resolutionDeg = 1, .rays = static_cast<uint64_t>(q(4000000, 400000)),
                                                          .luminousFlux = fluxY, .source = "maglite.lf.exr"}));
  });
  stage("maglite: sampling histograms and chi-square", "", [&] {
    const LightFieldGeometry& g = lf.geometry();
    const double u0 = g.uView(0) - 2 * g.du, u1 = g.uView(g.Nu - 1) + 2 * g.du;
    const double v0 = g.vView(0) - 2 * g.dv, v1 = g.vView(g.Nv - 1) + 2 * g.dv;
    const int bins = 24, n = q(400000, 60000);
    std::vector<double> hist(static_cast<size_t>(bins * bins), 0.0), expected(hist.size(), 0.0);
    Rng rng(7);
    for (int i = 0; i < n; ++i) {
      const EmissionSample s = sampler->sample({rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()});
      const int bx = static_cast<int>((s.ray.u - u0) / (u1 - u0) * bins), by = static_cast<int>((s.ray.v - v0) / (v1 - v0) * bins);
      if (bx >= 0 && bx < bins && by >= 0 && by < bins) hist[static_cast<size_t>(by * bins + bx)] += 1;
    }
    const int sub = 6;
    const double cell = (u1 - u0) / bins * (v1 - v0) / bins / (sub * sub);
    for (int by = 0; by < bins; ++by)
      for (int bx = 0; bx < bins; ++bx)
        for (int b = 0; b < sub; ++b)
          for (int a = 0; a < sub; ++a) {
            const double u = u0 + (bx + (a + 0.5) / sub) * (u1 - u0) / bins, v = v0 + (by + (b + 0.5) / sub) * (v1 - v0) / bins;
            expected[static_cast<size_t>(by * bins + bx)] += n * sampler->positionPdf(u, v) * cell;
          }
    const ChiSquareResult chi = chiSquareTest(hist, expected);
    // Marginals along u and v: histogram against density, in photons per mm.
    for (int axis = 0; axis < 2; ++axis) {
      Plot plot;
      plot.title = axis == 0 ? "Photon positions on S along u" : "Photon positions on S along v";
      plot.xLabel = axis == 0 ? "u (mm)" : "v (mm)";
      plot.yLabel = "photons per bin";
      PlotSeries h{{}, {}, "sampled", 0x1f77b4, 2.0, false}, d{{}, {}, "density of the table", 0xd62728, 2.0, true};
      const double lo = axis == 0 ? u0 : v0, hi = axis == 0 ? u1 : v1;
      for (int i = 0; i < bins; ++i) {
        double sh = 0, se = 0;
        for (int j = 0; j < bins; ++j) {
          const size_t k = axis == 0 ? static_cast<size_t>(j * bins + i) : static_cast<size_t>(i * bins + j);
          sh += hist[k];
          se += expected[k];
        }
        const double x0 = (lo + i * (hi - lo) / bins) * 1e3, x1 = (lo + (i + 1) * (hi - lo) / bins) * 1e3;
        for (double x : {x0, x1}) {
          h.x.push_back(x);
          h.y.push_back(sh);
        }
        d.x.push_back(0.5 * (x0 + x1));
        d.y.push_back(se);
      }
      plot.series = {h, d};
      writePlot(out_ / (axis == 0 ? "sampling_u.svg" : "sampling_v.svg"), plot);
    }
    report_.figure({{"sampling_u.svg", "u marginal"}, {"sampling_v.svg", "v marginal"}},
                   fmt::format("{} photons from the table of the setup-A Mag-Lite, binned on S ({} x {} bins), "
                               "against the position density the sampler reports (its pdf integrated over each bin). "
                               "Chi-square: {:.1f} with {} degrees of freedom, p = {:.3f}.",
                               n, bins, bins, chi.statistic, chi.degreesOfFreedom, chi.pValue),
                   420);
  });
  const IesProfile ies = readIes(out_ / "maglite.ies");
  const RaySet rays = readTm25(out_ / "maglite.tm25");
  report_.paragraph(fmt::format(
      "Export: <code>maglite.tm25</code> ({} equal-power rays starting on S, IES TM-25-13, {:.1f} MB; {} of "
      "the file's own header) and <code>maglite.ies</code> (LM-63-2019, type C, 1 degree steps, its centre on S "
      "recorded; scaled so its zonal flux, {:.4g}, is the light field's Eq. 10 flux in Y, {:.4g}).",
      N, static_cast<double>(fs::file_size(out_ / "maglite.tm25")) / 1e6, rays.header.rayCount == static_cast<uint64_t>(N) ? "the ray count" : "NOT the ray count",
      ies.totalFlux(), fluxY));
}

// One light, one answer (docs/METHOD.md section 3.1): the setup-A Mag-Lite's truth beside its
// signed projection, its non-negative projection and the photons a renderer gets from it.
void Demo::oneAnswer() {
  ReconstructionStudy r;
  stage("maglite: truth, projections and photons at 250 mm and 750 mm (maglite_A_*)", "", [&] {
    const auto lum = makeLuminaire("maglite");
    // Planes sized to the beam (what is brighter than 2 % of its peak, docs/ACCURACY.md).
    const BeamExtent beam = beamExtent(*lum, magliteA_->geometry().zS, kCoverageQuantile);
    std::vector<EvaluationPlane> planes;
    for (auto [name, z] : {std::pair{"250mm", 0.25}, std::pair{"750mm", 0.75}})
      planes.push_back(evaluationPlane(*lum, name, z, q(96, 48), beam, magliteA_->geometry().zS));
    ReconstructionOptions o;
    o.photons = static_cast<uint64_t>(q(4000000, 1000000));
    o.truthAccuracy = quick_ ? 0.03 : 0.01;
    o.pictures = out_.string();
    r = studyReconstruction("maglite_A", *lum, *magliteA_, planes, o);
  });
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const ReconstructionRow& x = r.rows[i];
    const std::string base = "maglite_A_" + x.plane;
    // One row of pictures a plane.
    const std::vector<Report::Picture> pics = {
        {base + "_truth.png", x.plane + ": the model's truth"},
        {base + "_signed.png", fmt::format("signed projection: {:.1f} %", 100 * x.signedError)},
        {base + "_nonnegative.png", fmt::format("non-negative projection: {:.1f} %", 100 * x.nonnegativeError)},
        {base + "_photons.png", fmt::format("its photons: {:.1f} %", 100 * x.photonsError)},
        {base + "_photons_clamped.png", fmt::format("photons of the clamp: {:.1f} %", 100 * x.clampedPhotonsError)}};
    rows.push_back({x.plane, fmt::format("{:.2f} %", 100 * x.signedError), fmt::format("{:.2f} %", 100 * x.nonnegativeError),
                    fmt::format("{:.2f} %", 100 * x.photonsError), fmt::format("{:.2f} %", 100 * x.photonsAgainstProjection),
                    fmt::format("{:.2f} %", 100 * x.photonNoise), fmt::format("{:.2f} %", 100 * x.clampedPhotonsError)});
    const std::string caption =
        i + 1 < r.rows.size()
            ? fmt::format("The setup-A Mag-Lite at {}: truth, projections and photons, one tone scale.", x.plane)
            : fmt::format(
                  "One light, one answer: the setup-A Mag-Lite (9 x 9 views, {:.1f} % of its coefficients negative, down "
                  "to {:.0f} % of the peak) on planes at 250 mm (above) and 750 mm, one tone scale per plane; the number "
                  "is the relative RMSE of the luminance against the truth. Every consumer reads the non-negative field "
                  "(the negative light moved to its nearest light, {:.1f} % of the flux, the Eq. 10 flux kept: its "
                  "photons carry {:.4f} of it): its photons are its projection up to their own noise. The paper's clamp "
                  "(last column) adds light where the dual rings. docs/METHOD.md section 3.1; all luminaires and "
                  "setups: docs/RESULTS.md.",
                  100 * r.negativeShare, 100 * r.mostNegative, 100 * r.movedFlux, r.eq10 > 0 ? r.photonFlux / r.eq10 : 0.0);
    report_.figure(pics, caption, 170);
  }
  report_.table({"plane", "signed projection", "non-negative projection", "its photons", "photons against the projection",
                 "photon noise", "photons of the clamp"},
                rows);
}

void Demo::nearFar() {
  report_.section("nearfar", "8. Near field against far field",
                  "An IES file is a far field: the light of a point at the lamp's centre. The measured light field "
                  "keeps where on the lamp each ray starts. Both projected onto planes at k times the lamp's size "
                  "(its 30 mm opening) beyond S, the far field's error against the light field falls with "
                  "distance: it is a good description only far away. The light field is the planned measurement of "
                  "section 4 (3 % on its far and near planes); the IES file is that measurement's own far field "
                  "(<code>maglite_planned.ies</code>, 1 degree steps).");
  std::optional<IesProfile> plannedIes;
  if (magliteAccurate_)
    stage("maglite: far field of the planned measurement (maglite_planned.ies)", "", [&] {
      // The far field of the same measurement as the light field, so the columns compare the
      // models (a point against the near field), not two measurements.
      const EmissionSampler sampler(magliteAccurateNonNegative());
      const Color flux = magliteAccurate_->totalFlux();
      plannedIes = farFieldIes(sampler, {.resolutionDeg = 1, .rays = static_cast<uint64_t>(q(4000000, 400000)),
                                         .luminousFlux = luminance(flux[0], flux[1], flux[2]), .source = "maglite_planned.lf.exr"});
      writeIes(out_ / "maglite_planned.ies", *plannedIes);
    });
  stage("near field against far field, with the truth (nearfar.svg)", "", [&] {
    const auto lum = makeLuminaire("maglite");
    const IesProfile ies = plannedIes ? *plannedIes : readIes(out_ / "maglite.ies");
    PlotSeries sf{{}, {}, "far field (IES) against the truth", 0x1f77b4, 2.0, false},
        sn{{}, {}, "light field against the truth", 0x2ca02c, 2.0, false},
        sfn{{}, {}, "far field against the light field", 0xd62728, 2.0, true},
        sw{{}, {}, "light field against the truth, whole plane", 0x2ca02c, 1.0, true};
    std::vector<std::vector<std::string>> rows;
    // The planned (accurate) measurement of section 4; the setup-A one where that did not run.
    const LightField& lf = magliteAccurate_ ? magliteAccurateNonNegative() : magliteANonNegative();
    const double nearPlanned = farPlaneDistance(*lum) / 4;  // the plan's near plane (section 4)
    for (double k : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 300.0}) {
      ProjectionSpec p;
      p.distance = lf.geometry().zS + 0.03 * k;
      p.width = p.height = 0.03 * (1 + 1.6 * k);
      p.resX = p.resY = q(64, 24);
      GroundTruthSpec gt;
      gt.plane = p;
      gt.targetRelativeRmse = quick_ ? 0.05 : 0.01;  // the truth's own noise is part of every column
      gt.maxPhotons = int64_t{1} << (quick_ ? 22 : 28);
      const Image truth = projectLuminaire(*lum, gt).irradiance;
      const Image near = project(lf, p), far = projectIes(ies, p);
      // Judged on the beam (the box brighter than 2 % of the truth's peak, the rule that sizes the
      // planner's planes and so its windows); the whole plane also holds the wide spill of the bare
      // filament, beyond the planned windows.
      const PixelBox beam = beamBox(truth);
      const double ef = relativeRmseY(far, truth, beam), en = relativeRmseY(near, truth, beam),
                   efn = relativeRmseY(far, near, beam), whole = relativeRmseY(near, truth);
      for (auto [series, e] : {std::pair{&sf, ef}, std::pair{&sn, en}, std::pair{&sfn, efn}, std::pair{&sw, whole}}) {
        series->x.push_back(std::log10(k));
        series->y.push_back(e);
      }
      rows.push_back({fmt::format("{:g}", k), fmt::format("{:.0f} mm", p.distance * 1e3),
                      fmt::format("{:.0f} x {:.0f} mm", (beam.x1 - beam.x0) * p.width / p.resX * 1e3,
                                  (beam.y1 - beam.y0) * p.height / p.resY * 1e3),
                      fmt::format("{:.3f}", en), fmt::format("{:.3f}", ef), fmt::format("{:.3f}", efn),
                      fmt::format("{:.3f}", whole), fmt::format("{:.1f} %", 100 * luminanceShareOutside(truth, beam)),
                      p.distance >= nearPlanned - 1e-9 ? "yes" : "no: nearer than its near plane"});
    }
    Plot plot;
    plot.title = "Near field and far field against distance (Mag-Lite)";
    plot.xLabel = "log10 of the distance beyond S in lamp sizes (30 mm)";
    plot.yLabel = "relative RMSE of the luminance";
    plot.yMin = 0;
    plot.series = {sn, sw, sf, sfn};
    writePlot(out_ / "nearfar.svg", plot);
    report_.figure({{"nearfar.svg", "error against distance"}},
                   "Relative RMSE of the luminance in the beam on planes at k lamp sizes (each plane 1 + 1.6 k "
                   "sizes wide; the beam: the box brighter than 2 % of the truth's peak).", 560);
    report_.table({"lamp sizes k", "plane (from the front)", "beam box", "light field vs truth", "far field vs truth",
                   "far vs light field", "light field vs truth, whole plane", "truth's light beyond the beam box",
                   "within the plan's distances"},
                  rows);
    report_.paragraph(
        "The planned measurement's windows hold the beam (what is brighter than 2 % of the peak on its far plane, "
        "as the planner's evaluation planes); the bare filament's direct light leaves the lamp's opening at up to "
        "50 degrees, dim but wide, and lies beyond them. It is the difference between the beam column and the "
        "whole plane's (the last but one): a truncation, which the error budget reports as the share of the flux "
        "outside the measured windows (section 4), not an error of the reconstruction. A plan for the whole "
        "plane needs windows to the plane's edge (<code>luxfield plan --distances</code> with a far plane that "
        "wide, or setup B with the screen nearer). The plan was made for its far plane and a quarter of it "
        "(187.5 mm from the front, k = 5.6): nearer than that (k = 5 and below, the last column) its grid step "
        "blurs the reflector's structure and the error grows as the plane nears the lamp; a plan for 3 % at 50 mm is beyond the 65-view limit (<code>luxfield plan "
        "--distances 50mm..750mm</code> says so and why).");
  });
}

// A manufacturer's measured ray file (tests/data/tm25, kept in the repository): imported into the
// basis, its projections beside the rays' own binned irradiance, its far field beside the rays'.
void Demo::rayFile() {
  report_.section("rayfile", "9. A manufacturer's ray file: the OSRAM LERTDUW S2WP imported",
                  "LED makers publish their near fields as IES TM-25 ray files. <code>luxfield import</code> "
                  "measures the rays into the basis as the paper measures a lamp, in software: every ray adds its "
                  "flux times the dual filter's weight on S to the M pixel it crosses (docs/RAYFILES.md). The file "
                  "is the maker's own measurement (100,000 rays, 337 lm), nobody here wrote it.");
  const fs::path file = fs::path(LUXFIELD_SOURCE_DATA) / "tm25" / "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY";
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    report_.paragraph(fmt::format("The ray file {} is not there (a binary moved away from its source tree): skipped.",
                                  htmlEscape(file.string())));
    return;
  }
  std::optional<RaySet> set;
  std::optional<RayList> rays;
  std::optional<RayImportPlan> plan;
  std::unique_ptr<LightField> lf;
  RayImportReport rep;
  const RayImportOptions options;
  stage("ray file: import the OSRAM LED (led.lf.exr)", "", [&] {
    set.emplace(readTm25(file));
    rays.emplace(set->rayList());
    plan.emplace(planRayImport(*rays, options));
    lf = std::make_unique<LightField>(importRays(*rays, *plan, options, "lm/m^2", "OSRAM LERTDUW S2WP (maker's ray file)",
                                                 rayFileProvenance(file.string(), *set), &rep));
    writeLightField(out_ / "led.lf.exr", *lf);
  });
  const LightFieldGeometry& g = plan->geometry;
  const double total = set->totalFlux(), captured = rep.capturedFlux[0];
  report_.paragraph(fmt::format(
      "Chosen from the data: S {} beyond the rays' start box ({} across), {} x {} views {} apart, M {} beyond S with "
      "windows of {} x {} pixels of {} (slopes to &plusmn;{:.2f}); {:.1f} rays per coefficient, {:.1f} % noise per "
      "view pixel. Flux: {:.2f} lm of the file's {:.2f} lm captured ({:.2f} %); {:.2f} % go backward or steeper than "
      "80&deg; (outside the two-plane parameterisation).",
      formatLength(g.zS - plan->sourceZMax), formatLength(plan->sourceSize), g.Nu, g.Nv, formatLength(g.du),
      formatLength(g.d), g.W, g.H, formatLength(g.ds), plan->slopeX, plan->raysPerCoefficient, 100 * rep.relativeNoise,
      captured, total, 100 * captured / total, 100 * (plan->backwardShare + plan->steepShare)));
  std::vector<std::vector<std::string>> rows;
  std::vector<Report::Picture> pics;
  stage("ray file: projections at 1, 5, 20 and 100 source sizes against the binned rays", "", [&] {
    for (const double k : {1.0, 5.0, 20.0, 100.0}) {
      const RayComparison c = compareWithRays(*lf, *rays, k * plan->sourceSize, 0.5 * plan->sourceSize);
      const double scale = toneMapScale(c.reference);
      const std::string name = fmt::format("led_{:g}", k);
      writeExr(out_ / (name + "_rays.exr"), c.reference);
      writeExr(out_ / (name + "_lf.exr"), c.measured);
      // Each picture enlarged to 192 pixels (nearest neighbour): the comparison's pixels are coarse.
      auto enlarged = [&](const Image& img) {
        const int f = std::max(1, 192 / img.width());
        Image big(img.width() * f, img.height() * f, 3, 0.0f);
        for (int y = 0; y < big.height(); ++y)
          for (int x = 0; x < big.width(); ++x)
            for (int ch = 0; ch < 3; ++ch) big.at(x, y, ch) = img.at(x / f, y / f, ch);
        return big;
      };
      writeToneMapped(out_ / (name + "_rays.png"), enlarged(c.reference), scale);
      writeToneMapped(out_ / (name + "_lf.png"), enlarged(c.measured), scale);
      pics.push_back({name + "_rays.png", fmt::format("{:g} sizes: the rays binned", k)});
      pics.push_back({name + "_lf.png", fmt::format("{:g} sizes: the light field ({:.1f} %)", k, 100 * c.error)});
      rows.push_back({fmt::format("{:g}", k), formatLength(c.plane.distance), fmt::format("{} x {}", c.plane.resX, c.plane.resY),
                      fmt::format("{:.0f}", c.minRaysLit), fmt::format("{:.2f} %", 100 * c.referenceNoise),
                      fmt::format("{:.2f} %", 100 * c.error), fmt::format("{:.2f} %", 100 * c.bound),
                      std::string(c.error <= c.bound ? "met" : "MISSED")});
    }
  });
  report_.figure(pics, "The LED's irradiance (lm/m<sup>2</sup>) on planes at k source sizes, each reaching 40&deg; "
                       "off the axis: the maker's rays binned beside the imported light field (exact reconstruction), "
                       "one tone scale per plane, at the finest resolution where every lit pixel of the binned rays "
                       "holds at least 400 rays.", 192);
  report_.table({"sizes k", "plane", "pixels", "rays per lit pixel (min)", "rays' own noise", "light field vs rays",
                 "bound sqrt(n&sup2; + 3 %&sup2;)", ""},
                rows);
  // The far field: the imported light field's IES against the rays binned by direction.
  stage("ray file: far field of the light field against the rays' (led.ies, led_rays.ies)", "", [&] {
    FarFieldSpec spec;
    spec.resolutionDeg = 5;
    spec.rays = q(4000000, 400000);
    spec.source = "led.lf.exr";
    const LightField nonneg = makeNonNegative(*lf);
    const EmissionSampler sampler(nonneg);
    const IesProfile mine = farFieldIes(sampler, spec);
    spec.source = file.filename().string();
    const IesProfile theirs = farFieldIesOfRays(*set, spec);
    writeIes(out_ / "led.ies", mine);
    writeIes(out_ / "led_rays.ies", theirs);
    PlotSeries a{{}, {}, "rays binned by direction", 0x1f77b4, 2.0, false}, b{{}, {}, "imported light field", 0xd62728, 2.0, true};
    const size_t nv = mine.vertical.size(), nh = mine.horizontal.size();
    double num = 0, den = 0;
    for (size_t i = 0; i < nv; ++i) {
      double sa = 0, sb = 0;
      for (size_t j = 0; j + 1 < nh; ++j) {
        sa += theirs.candela[j * nv + i];
        sb += mine.candela[j * nv + i];
      }
      sa /= static_cast<double>(nh - 1);
      sb /= static_cast<double>(nh - 1);
      a.x.push_back(mine.vertical[i]);
      a.y.push_back(sa);
      b.x.push_back(mine.vertical[i]);
      b.y.push_back(sb);
      if (mine.vertical[i] <= 80) {
        num += (sa - sb) * (sa - sb);
        den += sa * sa;
      }
    }
    Plot plot;
    plot.title = "OSRAM LERTDUW S2WP: intensity against the angle from the axis (mean over azimuth)";
    plot.xLabel = "angle from the axis (deg)";
    plot.yLabel = "intensity (cd)";
    plot.yMin = 0;
    plot.series = {a, b};
    writePlot(out_ / "led_farfield.svg", plot);
    report_.figure({{"led_farfield.svg", "far field"}},
                   fmt::format("Far field (5&deg; bins) of the imported light field (<code>luxfield ies led.lf.exr</code>, "
                               "{:.1f} lm) against the maker's rays binned by direction (<code>luxfield ies RAYFILE</code>, "
                               "{:.1f} lm): they differ by {:.2f} % (relative RMS of the azimuth mean up to 80&deg;).",
                               mine.totalFlux(), theirs.totalFlux(), 100 * std::sqrt(num / den)),
                   560);
  });
}

// The showcase (scenes/showcase/, docs/SCENE.md): each measured lamp where its near field shows,
// rendered with photon maps (two seeds: their mean, and the noise from their difference) and
// beside it the same scene lit by the lamp's own far field (`render --far-field`).
struct ShowcaseSettings {
  const char* name;
  const char* title;
  double directRadius;  // m: the direct map's largest search radius, at the scene's scale
  const char* farFieldMisses;
};
constexpr ShowcaseSettings kShowcase[] = {
    {"projector", "the planned slide projector 1 m from a wall, a sideboard below the picture", 0.01,
     "The far field keeps the directions of the light but not where on the lens each ray leaves: a slide point's "
     "rays cross the whole 50 mm aperture and meet on the wall, while from one point their directions spread over "
     "about 3 degrees, so the far field blurs the slide by about the aperture (and its 1-degree bins by 17 mm more "
     "at 1 m). The objects below are lit by the wall's bounce. The slide reads mirrored: the built-in slide is "
     "drawn for the projection images' convention, the plane seen from beyond it (docs/SCENE.md)."},
    {"maglite", "the planned Mag-Lite 35 cm from a wall", 0.005,
     "The far field draws the dark centre of the Mag-Lite's far field (section 8), the filament's shadow in the "
     "reflector, which forms only at a distance; at 35 cm the near field's spot is filled in. The faint square "
     "around the spot is the measurement's window: the flux outside it is not measured (section 4)."},
    {"bike-light", "the planned bike light on a cloister walk at night", 0.01,
     "Each stripe on the floor and the wall is an LED imaged by one lenslet strip at the light's edges. The far "
     "field sends the stripes in the same directions from one point, but blurs them by its 1-degree bins (3 cm at "
     "2 m) and by where on the 50 mm opening each strip sits, and the farthest, dimmest ones lose their edges to "
     "its photons' noise."},
    {"led", "the imported OSRAM LED 3 cm above a plate with a post and a bead", 0.0008,
     "At 3 cm the LED's emitting area and its ray file's spread of origins shape the pool of light and the "
     "shadows' penumbrae; the far field's point gives hard shadows and an inverse-square fall-off from one point."},
};

void Demo::renders() {
  report_.section("renders", "10. Rendering with the measured light",
                  "Each measured lamp in a scene where its near field shows (<code>scenes/showcase/</code>), rendered "
                  "with photon maps at full size (direct light from the direct map, the paper's choice for "
                  "directional sources; quasi-random photons, the epanechnikov kernel, final gathering), beside the "
                  "same scene lit by the lamp's own far field (<code>luxfield render SCENE --far-field</code>: a "
                  "point light at its photometric centre with what <code>luxfield ies</code> writes for it). Each "
                  "frame is two renders with different seeds; the noise is their difference over the 16 x 9 "
                  "regions holding light (<code>render --seeds 2</code>). The difference image is far field minus "
                  "near field: red where the far field is brighter, blue where darker, full colour at 50 % of the "
                  "lit level. Pictures: the filmic tone curve (exposure from the lit pixels), the EXR beside each "
                  "is linear.");
  // The bike light has no planned measurement in section 4 (its near field cannot reach 3 %: the
  // lenslet strips' stripes need views finer than 65 x 65 allow); here it is planned for 20 % on
  // a coarser evaluation grid, enough to light a scene with its stripes.
  stage("bike-light: plan for 20 % and simulate it (bike-light_planned.lf.exr)", "", [&] {
    const auto lum = makeLuminaire("bike-light");
    PlanRequest req;
    req.accuracy = quick_ ? 0.3 : 0.2;
    req.resX = q(60, 24);
    req.maxViews = q(65, 17);
    req.pilots = 0;
    Plan plan = planMeasurement(*lum, req);
    if (quick_) {
      plan.chosen.spec.idealFilter = true;
      plan.chosen.spec.accuracy = std::max(plan.chosen.spec.accuracy, 0.05);
    }
    writeLightField(out_ / "bike-light_planned.lf.exr", simulate(*lum, plan.chosen.spec));
  });
  std::vector<std::vector<std::string>> rows;
  for (const ShowcaseSettings& sc : kShowcase) {
    const ShowcaseScene* scene = nullptr;
    for (const ShowcaseScene& x : kShowcaseScenes)
      if (std::string(x.name) == sc.name) scene = &x;
    LUXFIELD_CHECK(scene != nullptr);
    nlohmann::json j = parseJsonText(scene->json, fmt::format("scenes/showcase/{}.json", sc.name));
    // The light files are the demo's outputs beside the scene.
    for (auto& l : j["lights"])
      if (l.contains("file")) l["file"] = fs::path(l["file"].get<std::string>()).filename().string();
    const int w = q(1280, 320), h = q(720, 180);
    j["camera"]["resolution"] = {w, h};
    const std::string name = fmt::format("showcase_{}", sc.name);
    const fs::path sceneFile = out_ / (name + ".json");
    if (!fs::exists(out_ / j["lights"][0]["file"].get<std::string>())) continue;  // a light this run did not make
    writeTextFileAtomic(sceneFile, j.dump(1) + "\n");
    PhotonRenderOptions o;
    o.photons = {q(3000000, 100000), q(1500000, 50000), 0};  // per seed
    o.photonNumbers = PhotonNumbers::QuasiRandom;
    o.density.kernel = DensityKernel::Epanechnikov;
    o.density.k = 32;
    o.directRadius = sc.directRadius;
    o.direct = DirectMode::Map;
    o.spp = 1;
    o.gatherRays = q(32, 8);
    struct Frame {
      SeededRender r;
      double seconds = 0;
    };
    auto render = [&](bool farField) {
      SceneOptions so;
      so.farField = farField;
      const auto s = loadScene(sceneFile, so);
      const auto t0 = std::chrono::steady_clock::now();
      Frame f;
      f.r = renderWithSeeds(
          [&](uint64_t seed) {
            PhotonRenderOptions os = o;
            os.seed = seed;
            return renderPhotonMap(*s, os);
          },
          2, 1);
      f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return f;
    };
    Frame near, far;
    stage(fmt::format("showcase: {} ({}x{}, photon maps, two seeds)", sc.name, w, h), "", [&] { near = render(false); });
    stage(fmt::format("showcase: {}, far field", sc.name), "", [&] { far = render(true); });
    writeImage(out_ / (name + ".exr"), near.r.image);
    writeRenderPreview(out_ / (name + ".png"), near.r.image, ToneCurve::Filmic, std::nan(""));
    writeImage(out_ / (name + "_far.exr"), far.r.image);
    // One exposure for both: the far field's picture is comparable with the near field's.
    const double stops = std::log2(litExposureScale(near.r.image));
    writeRenderPreview(out_ / (name + "_far.png"), far.r.image, ToneCurve::Filmic, stops);
    // The lit level: the mean luminance of the lit regions of the near field.
    const std::vector<double> mn = regionMeans(near.r.image, 16, 9), mf = regionMeans(far.r.image, 16, 9);
    const double peak = *std::max_element(mn.begin(), mn.end());
    double level = 0;
    int lit = 0;
    std::vector<double> diffs;
    for (size_t i = 0; i < mn.size(); ++i)
      if (mn[i] >= 0.05 * peak) {
        level += mn[i];
        ++lit;
        diffs.push_back(std::abs(mf[i] / mn[i] - 1));
      }
    level /= std::max(1, lit);
    std::sort(diffs.begin(), diffs.end());
    writePng(out_ / (name + "_diff.png"), signedDifferenceMap(far.r.image, near.r.image, level, 0.5), {.bitDepth = 8});
    const double medianDiff = diffs.empty() ? 0 : diffs[diffs.size() / 2], worstDiff = diffs.empty() ? 0 : diffs.back();
    report_.figure({{name + ".png", "near field (the light field)"},
                    {name + "_far.png", "far field (its ies, at one point)"},
                    {name + "_diff.png", "far minus near"}},
                   fmt::format("<b>{}</b> ({}x{}): near field {:.0f} s, noise median {:.2f} %, worst {:.2f} % over {} lit "
                               "regions; far field {:.0f} s, noise {:.2f} % / {:.2f} %. The far field's region means "
                               "differ from the near field's by {:.1f} % (median) and up to {:.0f} %. {}",
                               sc.title, w, h, near.seconds, 100 * near.r.noise.median, 100 * near.r.noise.worst,
                               near.r.noise.regions, far.seconds, 100 * far.r.noise.median, 100 * far.r.noise.worst,
                               100 * medianDiff, 100 * worstDiff, sc.farFieldMisses),
                   360);
    rows.push_back({sc.name, fmt::format("{}x{}", w, h), fmt::format("{:.0f} s", near.seconds),
                    fmt::format("{:.2f} %", 100 * near.r.noise.median), fmt::format("{:.2f} %", 100 * near.r.noise.worst),
                    std::to_string(near.r.noise.regions), fmt::format("{:.0f} s", far.seconds),
                    fmt::format("{:.1f} %", 100 * medianDiff), fmt::format("{:.0f} %", 100 * worstDiff)});
  }
  report_.table({"scene", "size", "near field", "noise (median)", "noise (worst)", "lit regions", "far field",
                 "far vs near (median region)", "far vs near (worst region)"},
                rows);
}

void Demo::run() {
  ensureOutputDirectory(out_);
  ownCaptureFolder();
  if (!quiet()) std::printf("luxfield demo -> %s/%s\n", out_.string().c_str(), quick_ ? " (quick)" : "");
  report_.paragraph(
      "luxfield takes real light sources from measurement to physically based rendering, after Goesele, Granier, "
      "Heidrich and Seidel, <em>Accurate Light Source Acquisition and Rendering</em> (SIGGRAPH 2003). A lamp's "
      "near field, its full 4D light field, is measured by projecting it optically into a finite basis: printed "
      "dual filters on a plane S in front of the lamp, irradiance recorded on a plane M behind them. From those "
      "images the light field is reconstructed exactly, stored, importance-sampled in constant time and rendered. "
      "Everything on this page was computed by <code>luxfield demo</code>" +
      std::string(quick_ ? " in its quick mode (every size reduced)" : "") + "; every picture is a file beside it.");
  bases();
  projector();
  maglite();
  accurate();
  report_.section("errors", "Error table: dual against box against pinhole",
                  "Relative RMSE of the luminance against the ground truth computed straight from the luminaire "
                  "model, at equal view counts (and the planned measurements of section 4). The paper's claim is "
                  "that optical prefiltering with the dual avoids the aliasing of point sampling.");
  report_.table({"luminaire", "plane", "prefilter", "views", "relative RMSE"}, errorRows_);
  convergence();
  capture();
  sampling();
  oneAnswer();
  nearFar();
  rayFile();
  renders();
  report_.section("timings", "Timings",
                  fmt::format("Every stage of this run on this machine ({} threads), beside the paper's figure for "
                              "the same step where it gives one (a 1 GHz Pentium III, 2003). Total {}.",
                              std::thread::hardware_concurrency(), fmtSeconds(total_)));
  report_.table({"stage", "time here", "paper"}, timings_);
  report_.write(out_ / "report.html");
  if (!quiet()) std::printf("wrote %s (%s in all)\n", (out_ / "report.html").string().c_str(), fmtSeconds(total_).c_str());
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand("demo", "Run the whole pipeline on the built-in defaults and write report.html");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", a->quick, "Every size reduced (about 100 s on 2 cores; what the report test runs)");
  cmd->callback([a] { Demo(a->out, a->quick).run(); });
}

}  // namespace luxfield::cli
