// The demo's measurement sections (demo.h): bases and filters, the slide projector, the Mag-Lite
// in setups A and B, the planned measurements, convergence and the capture folder.
#include "demo.h"

namespace luxfield::cli {

void Demo::bases() {
  section("bases");
  for (const std::string& name : basisNames())
    stage(fmt::format("basis {}: dual and plots", name), "", [&] {
      const BasisPair pair = makeBasisPair(name);
      writeBasisPlot(pair, (out_ / fmt::format("basis_{}.svg", name)).string());
      writeBasisPlot(pair, (out_ / fmt::format("basis_{}.png", name)).string());
    });
  report_.figure(
      {{"basis_bellq.svg", "bellq and its dual (Fig. 4)"}, {"basis_hat.svg", "hat and its dual"}},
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
  report_.figure(
      {{"filters/dual_positive.png", "positive slide"},
       {"filters/dual_negative.png", "negative slide"}},
      fmt::format(
          "The print-ready slides of a 30 mm bellq dual at 1016 dpi ({0} x {0} pixels, 16-bit, "
          "with the print resolution in the file): E = {1:.4f} E<sub>+</sub> - {2:.4f} "
          "E<sub>-</sub>. <code>filters/filters.json</code> has the scale factors and the error "
          "analysis of the printed result.",
          slides.side, slides.scalePositive, slides.scaleNegative),
      260);
}

// Fig. 6: a light field's projections from just past the lens to the focus plane at 1 m.
void Demo::projectorSequence(const LightField& lf) {
  std::vector<Report::Picture> pics;
  for (double z : {0.03, 0.06, 0.125, 0.25, 0.5, 1.0}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = std::max(0.04, 0.6 * z);
    p.height = p.width * 2 / 3;
    p.resX = q(180, 90);
    p.resY = q(120, 60);
    const Image img = project(lf, p);
    const std::string name = fmt::format("projector_sequence_{:04.0f}mm.png", z * 1e3);
    writeToneMapped(out_ / name, img, toneMapScale(img));
    pics.push_back({name, fmt::format("{:.0f} mm ({:.2f} m wide)", z * 1e3, p.width)});
  }
  report_.figure(
      pics,
      "Projections of the measured light field onto planes from just past the lens to the "
      "focus plane at 1 m (each tone-mapped on its own): the slide comes into focus only at "
      "the far end, the directional structure a far-field diagram cannot hold.",
      180);
}

void Demo::projector() {
  section("projector");
  const auto lum = makeLuminaire("slide-projector", {{"aperture", "10mm"}});
  const int views = q(9, 5), res = q(80, 40);
  std::vector<PrefilterRun> runs;
  for (auto [name, basis, pre, width] : {std::tuple{"dual_8mm", "bellq", Prefilter::Dual, 8e-3},
                                         std::tuple{"box", "hat", Prefilter::Box, 8e-3},
                                         std::tuple{"pinhole", "hat", Prefilter::Pinhole, 8e-3},
                                         std::tuple{"dual_12mm", "bellq", Prefilter::Dual, 12e-3}})
    stage(fmt::format("projector: simulate setup A, {}, {}x{} views", name, views, views), "", [&] {
      runs.push_back({name, simulateSetupA(*lum, basis, pre, width, 20e-3, res, views)});
    });
  {
    // Setup B: the filter in a board, a screen 10 cm behind it photographed by a calibrated
    // camera, with sensor noise and the 5 x 5 median.
    const SimulationSpec b = setupB(0.1, views, 8e-3 / 4, q(80, 40), 0.08, q(128, 32), true, 5);
    stage(fmt::format("projector: simulate setup B, noise, 5x5 median, {}x{} views", views, views),
          "", [&] {
            runs.push_back({"setupB", simulate(*lum, b)});
          });
  }
  writeLightField(out_ / "projector.lf.exr", runs[0].lf);
  stage("projector: projections from the lens to the focus plane (Fig. 6)", "",
        [&] { projectorSequence(runs[0].lf); });
  std::vector<std::pair<std::string, const LightField*>> lfs;
  for (const PrefilterRun& r : runs) lfs.push_back({r.name, &r.lf});
  for (auto [label, z, w, h] : {std::tuple{"focus plane, 1 m", 1.0, 0.6, 0.4},
                                std::tuple{"a quarter: 250 mm", 0.25, 0.16, 0.11}}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = w;
    p.height = h;
    p.resX = q(150, 60);
    p.resY = q(100, 40);
    std::vector<double> e;
    stage(fmt::format("projector: truth and reconstructions at {:.0f} mm", z * 1e3), "", [&] {
      e = compareOnPlane(fmt::format("projector_{:04.0f}mm", z * 1e3), *lum, p, lfs,
                         std::string("projector, ") + label);
    });
    for (size_t i = 0; i < runs.size(); ++i)
      errorRows_.push_back({"projector", label,
                            runs[i].name == "setupB" ? "dual_8mm (setup B)" : runs[i].name,
                            fmt::format("{}x{}", views, views), fmt::format("{:.3f}", e[i])});
  }
}

// Exact (Eq. 8) against approximate (Eq. 16) reconstruction of a light field at 75 cm, beside the
// truth compareOnPlane wrote there.
void Demo::exactAgainstApproximate(const LightField& lf) {
  ProjectionSpec p;
  p.distance = 0.75;
  p.width = p.height = 1.2;
  p.resX = p.resY = q(128, 48);
  const Image exact = project(lf, p);
  p.method = Reconstruction::Approximate;
  const Image approx = project(lf, p);
  const Image truth = readExr(out_ / "maglite_0750mm_truth.exr");
  const double scale = toneMapScale(truth);
  writeToneMapped(out_ / "maglite_0750mm_approx.png", approx, scale);
  report_.figure(
      {{"maglite_0750mm_truth.png", "ground truth"},
       {"maglite_0750mm_dual.png", fmt::format("exact: {:.3f}", relativeRmseY(exact, truth))},
       {"maglite_0750mm_approx.png",
        fmt::format("approximate: {:.3f}", relativeRmseY(approx, truth))}},
      fmt::format(
          "Exact (Eq. 8) against approximate (Eq. 16: the measured views taken as the "
          "coefficients, deconvolved) reconstruction at 75 cm; they differ by {:.3f} (relative "
          "RMSE).",
          relativeRmseY(approx, exact)),
      200);
}

void Demo::maglite() {
  section("maglite");
  const auto lum = makeLuminaire("maglite");
  const int views = q(9, 5), res = q(80, 40);
  std::vector<PrefilterRun> runs;
  for (auto [name, basis, pre] :
       {std::tuple{"dual", "bellq", Prefilter::Dual}, std::tuple{"box", "hat", Prefilter::Box},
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
  report_.figure(
      {{"maglite_views.png", "setup A, dual filter: every view"}},
      fmt::format(
          "The {0} x {0} measured views E<sub>mn</sub> on M (view (0, 0) bottom left; "
          "positive-minus-negative combinations, clamped at 0 for display). Each is the lamp "
          "seen through one filter position; the window moves with the filter.",
          views),
      q(640, 320));
  // The paper's "Mag-Lite Medium": 7 x 7 views, 20 mm dual.
  const SimulationSpec b = setupB(0.2, q(7, 5), 20e-3 / 4, q(40, 20), 0.1, q(128, 32), true, 3);
  const LightFieldGeometry& g = b.geometry;
  stage(fmt::format("maglite: simulate setup B, noise, 5x5 median, {}x{} views", g.Nu, g.Nv), "",
        [&] {
          runs.push_back({"setupB", simulate(*lum, b)});
        });
  std::vector<std::pair<std::string, const LightField*>> lfs;
  for (const PrefilterRun& r : runs) lfs.push_back({r.name, &r.lf});
  for (auto [label, z, w] :
       {std::tuple{"75 cm", 0.75, 1.2}, std::tuple{"a quarter: 187.5 mm", 0.1875, 0.3}}) {
    ProjectionSpec p;
    p.distance = z;
    p.width = p.height = w;
    p.resX = p.resY = q(128, 48);
    std::vector<double> e;
    stage(fmt::format("maglite: truth and reconstructions at {:.1f} mm", z * 1e3), "", [&] {
      e = compareOnPlane(fmt::format("maglite_{:04.0f}mm", z * 1e3), *lum, p, lfs,
                         std::string("Mag-Lite, ") + label);
    });
    for (size_t i = 0; i < runs.size(); ++i)
      errorRows_.push_back(
          {"maglite", label, runs[i].name == "setupB" ? "dual (setup B)" : runs[i].name,
           fmt::format("{}x{}", runs[i].lf.geometry().Nu, runs[i].lf.geometry().Nv),
           fmt::format("{:.3f}", e[i])});
  }
  stage("maglite: approximate reconstruction (Eq. 16) at 75 cm", "",
        [&] { exactAgainstApproximate(runs[0].lf); });
}

// Planned measurements: `luxfield plan` for 3 % on the far and near planes, the simulation it
// recommends, and the result beside the truth.
// The planner's measurement of one luminaire for the target on planes of `res` pixels (one pilot
// checks the blur model by simulation and corrects it; the measurement that follows verifies).
Plan Demo::planFor(const std::string& name, const Luminaire& lum, double target, int res) {
  PlanRequest req;
  req.accuracy = target;
  req.resX = res;
  req.maxViews = q(65, 17);
  req.pilots = 1;
  Plan plan;
  stage(fmt::format("{}: plan for {:.0f} %", name, 100 * target), "",
        [&] { plan = planMeasurement(lum, req); });
  if (quick_) {  // the quick report only shows the way: ideal filters, a looser integral
    plan.chosen.spec.idealFilter = true;
    plan.chosen.spec.accuracy = std::max(plan.chosen.spec.accuracy, 0.05);
  }
  return plan;
}

void Demo::accurate() {
  section("accurate");
  const double target = quick_ ? 0.15 : 0.03;
  std::vector<std::vector<std::string>> rows;
  for (auto [name, res] :
       {std::pair{"slide-projector", q(300, 40)}, std::pair{"maglite", q(150, 32)}}) {
    const auto lum = makeLuminaire(name);
    Plan plan = planFor(name, *lum, target, res);
    const LightFieldGeometry& g = plan.chosen.spec.geometry;
    SimulationReport rep;
    std::unique_ptr<LightField> lf;
    stage(fmt::format("{}: simulate the plan, setup {}, {}x{} views of {}x{}", name,
                      toString(plan.chosen.setup), g.Nu, g.Nv, g.W, g.H),
          "", [&] { lf = std::make_unique<LightField>(simulate(*lum, plan.chosen.spec, &rep)); });
    const double truncation =
        truncatedFlux(*lum, g, plan.chosen.spec.basis, plan.chosen.spec.prefilter);
    const std::string short_ = std::string(name) == "maglite" ? "maglite" : "projector";
    writeLightField(out_ / (short_ + "_planned.lf.exr"), *lf);
    for (const EvaluationPlane& e : plan.planes) {
      std::vector<double> err;
      stage(fmt::format("{}: planned measurement against the truth at {:.0f} mm", name,
                        e.plane.distance * 1e3),
            "", [&] {
              err = compareOnPlane(
                  fmt::format("{}_planned_{:04.0f}mm", short_, e.plane.distance * 1e3), *lum,
                  e.plane, {{"planned", lf.get()}},
                  fmt::format("{}, planned measurement, {} plane {:.0f} mm ({} x {} px)", name,
                              e.name, e.plane.distance * 1e3, e.plane.resX, e.plane.resY),
                  quick_ ? 0.05 : 0.007);
            });
      const size_t i = &e == &plan.planes[0] ? 0 : 1;
      rows.push_back(
          {name, fmt::format("{} {:.0f} mm", e.name, e.plane.distance * 1e3),
           fmt::format("setup {}, {}x{} views, {} mm step, {}x{} px of {:.2f} mm, d = {:.0f} mm",
                       toString(plan.chosen.setup), g.Nu, g.Nv, fmt::format("{:.2f}", g.du * 1e3),
                       g.W, g.H, g.ds * 1e3, g.d * 1e3),
           fmt::format("{:.2f} %", 100 * plan.chosen.predicted[i]),
           plan.pilotConfirmed ? fmt::format("{:.2f} %", 100 * plan.pilots.back().measured[i])
                               : std::string("-"),
           fmt::format("{:.2f} %", 100 * err[0]), err[0] <= target ? "met" : "MISSED",
           fmt::format("{:.1f} %", 100 * truncation)});
      errorRows_.push_back({name, fmt::format("{} {:.0f} mm", e.name, e.plane.distance * 1e3),
                            "dual (planned, setup B)", fmt::format("{}x{}", g.Nu, g.Nv),
                            fmt::format("{:.3f}", err[0])});
    }
    if (std::string(name) == "maglite") magliteAccurate_ = std::move(lf);
  }
  report_.table(
      {"luminaire", "plane", "planned measurement", "predicted", "pilot (ideal filter)",
       "measured vs truth", fmt::format("{:.0f} %", 100 * target), "flux outside the windows"},
      rows);
}

// A small convergence study (luxfield study convergence; the full one: scripts/convergence.sh).
void Demo::convergence() {
  section("convergence");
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
      pics.push_back({fmt::format("convergence/convergence_{}_B_{}.svg", l, plane),
                      fmt::format("{}, {} plane", l, plane)});
  report_.figure(pics,
                 "Relative RMSE of the luminance against the views per axis (log-log), per "
                 "prefilter with its fitted rate.",
                 420);
}

// out/capture may be replaced only when it is a capture this demo wrote; checked before any work.
bool Demo::ownCaptureFolder() const {
  const fs::path dir = out_ / "capture";
  if (!fs::exists(dir)) return false;
  bool ours = false;
  try {
    ours = parseJsonText(readTextFile(dir / "capture.json"), (dir / "capture.json").string())
               .contains("simulated");
  } catch (const std::exception&) {
  }
  if (!ours)
    fail("demo: {} exists and is not a capture the demo wrote; move it away", dir.string());
  return true;
}

void Demo::capture() {
  section("capture");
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
  stage(
      fmt::format("capture: camera simulator, setup B, {} images", g.Nu * g.Nv * 2 * cam.exposures),
      "", [&] { writeSimulatedCapture(*lum, b, cam, dir, &cr); });
  ProcessReport pr;
  std::unique_ptr<LightField> processed;
  stage("capture: luxfield process (HDR, rectification, assembly)", "1-2 min per view by hand",
        [&] {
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
    if (s.m == 2 && s.n == 2 && s.slide == "positive")
      centre = (fs::path("capture") / s.exposures[1].file).string();
  report_.figure(
      {{"capture/calibration.png", "calibration target (reference points)"},
       {centre, "view [2, 2], positive slide, middle exposure"}},
      fmt::format(
          "Two of the capture's {} camera images ({} x {} pixels, 8-bit). The processed light "
          "field differs from the direct simulation of the same measurement by {:.2f} % "
          "(relative L2 of the views); the homography's residual is {:.3f} px; flux {:.4g} "
          "against {:.4g} W.",
          cr.images, cam.width, cam.height, 100 * std::sqrt(num / den), pr.homographyRmsPixels,
          processed->totalFlux()[1], direct.totalFlux()[1]),
      300);
}

}  // namespace luxfield::cli
