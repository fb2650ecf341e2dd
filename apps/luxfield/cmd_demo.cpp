// luxfield demo --out out/: the whole pipeline on built-in defaults, and out/report.html.
//
// Print-ready filters -> simulated acquisition of the slide projector and the Mag-Lite (setup
// A with the dual, box and pinhole prefilters; setup B; a camera-simulator capture processed
// back) -> exact and approximate reconstruction -> projections beside the ground truth with
// error maps -> importance table, emission, sampling histograms -> TM-25 and IES export, near
// against far field -> the showcase (scenes/showcase/: each measured lamp rendered with photon
// maps beside its own far field).
// Every stage reports its time; --quick shrinks every size (the report test uses it).
#include "demo.h"
#include "demo_sections.h"

namespace luxfield::cli {
namespace {

struct DemoArgs {
  std::string out = "out";
  bool quick = false;
};

}  // namespace

SimulationSpec setupB(double d, int views, double du, int W, double window, int maxSamples,
                      bool noisy, uint64_t seed) {
  SimulationSpec b = setupSimulation({.setup = Setup::B,
                                      .viewsU = views,
                                      .viewsV = views,
                                      .spacing = du,
                                      .gap = 0.02,
                                      .distance = d,
                                      .windowWidth = window,
                                      .windowHeight = window,
                                      .resX = W,
                                      .resY = W});
  b.maxSamplesPerPixel = maxSamples;
  b.accuracy = 0.01;  // as setup A's runs (the noise is larger still)
  b.noise.enabled = noisy;
  b.noise.median5x5 = noisy;
  b.seed = seed;
  return b;
}

const nlohmann::json& demoText() {
  static const nlohmann::json text =
      parseJsonText(kDemoSections, "apps/luxfield/demo_sections.json");
  return text;
}

std::string fmtSeconds(double s) {
  return s < 10 ? fmt::format("{:.2f} s", s) : fmt::format("{:.0f} s", s);
}

LightField Demo::simulateSetupA(const Luminaire& lum, const std::string& basis, Prefilter pre,
                                double dualWidth, double sensor, int res, int views) {
  // The grid step of the bellq dual of this width, whatever basis is simulated: the same views for
  // every basis compared.
  SimulationSpec sim =
      setupSimulation({.setup = Setup::A,
                       .viewsU = views,
                       .viewsV = views,
                       .spacing = dualWidth / makeBasisPair("bellq").dualWidthInSteps(),
                       .gap = 0.02,
                       .distance = 0.035,
                       .windowWidth = sensor,
                       .windowHeight = sensor,
                       .resX = res,
                       .resY = res});
  sim.basis = basis;
  sim.prefilter = pre;
  sim.accuracy = 0.01;
  sim.maxSamplesPerPixel = q(128, 32);
  return simulate(lum, sim);
}

std::vector<double> Demo::compareOnPlane(
    const std::string& prefix, const Luminaire& lum, const ProjectionSpec& plane,
    const std::vector<std::pair<std::string, const LightField*>>& lfs, const std::string& label,
    double truthAccuracy) {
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
  std::vector<Image> strip{truth};
  for (const auto& [name, lf] : lfs) {
    const Image img = project(*lf, plane);
    strip.push_back(img);
    writeExr(out_ / fmt::format("{}_{}.exr", prefix, name), img);
    writeToneMapped(out_ / fmt::format("{}_{}.png", prefix, name), img, scale);
    writePng(out_ / fmt::format("{}_{}_error.png", prefix, name), errorMap(img, truth),
             {.bitDepth = 8});
    e.push_back(relativeRmseY(img, truth));
    pics.push_back(
        {fmt::format("{}_{}.png", prefix, name), fmt::format("{}: {:.3f}", name, e.back())});
    errs.push_back({fmt::format("{}_{}_error.png", prefix, name), fmt::format("{} error", name)});
  }
  writePng(out_ / (prefix + "_row.png"), sideBySide(strip, 4, 1.0f, scale),
           {.bitDepth = 8, .srgbEncode = true});
  report_.figure(pics,
                 htmlEscape(label) +
                     ": reconstructions (exact, Eq. 8) beside the ground truth, one tone "
                     "scale; the number is the relative RMSE of the luminance.",
                 200);
  report_.figure(
      errs,
      "Error maps |Y - Y<sub>truth</sub>| / max Y<sub>truth</sub>, black (0) to white (25 %).",
      200);
  return e;
}

void Demo::run() {
  ensureOutputDirectory(out_);
  ownCaptureFolder();
  if (!quiet())
    std::printf("luxfield demo -> %s/%s\n", out_.string().c_str(), quick_ ? " (quick)" : "");
  report_.paragraph(
      "luxfield takes real light sources from measurement to physically based rendering, after "
      "Goesele, Granier, "
      "Heidrich and Seidel, <em>Accurate Light Source Acquisition and Rendering</em> (SIGGRAPH "
      "2003). A lamp's "
      "near field, its full 4D light field, is measured by projecting it optically into a finite "
      "basis: printed "
      "dual filters on a plane S in front of the lamp, irradiance recorded on a plane M behind "
      "them. From those "
      "images the light field is reconstructed exactly, stored, importance-sampled in constant "
      "time and rendered. "
      "Everything on this page was computed by <code>luxfield demo</code>" +
      std::string(quick_ ? " in its quick mode (every size reduced)" : "") +
      "; every picture is a file beside it.");
  bases();
  projector();
  maglite();
  accurate();
  section("errors");
  report_.table({"luminaire", "plane", "prefilter", "views", "relative RMSE"}, errorRows_);
  convergence();
  capture();
  sampling();
  oneAnswer();
  nearFar();
  rayFile();
  renders();
  report_.section(
      "timings", "Timings",
      fmt::format(
          "Every stage of this run on this machine ({} threads), beside the paper's figure for "
          "the same step where it gives one (a 1 GHz Pentium III, 2003). Total {}.",
          std::thread::hardware_concurrency(), fmtSeconds(total_)));
  report_.table({"stage", "time here", "paper"}, timings_);
  report_.write(out_ / "report.html");
  if (!quiet())
    std::printf("wrote %s (%s in all)\n", (out_ / "report.html").string().c_str(),
                fmtSeconds(total_).c_str());
}

void addDemoCommand(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Run the whole pipeline on the built-in defaults and write report.html");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", a->quick,
                "Every size reduced (about a minute on 2 cores; what the report test runs)");
  cmd->callback([a] { Demo(a->out, a->quick).run(); });
}

}  // namespace luxfield::cli
