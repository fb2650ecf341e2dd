// luxfield simulate ... --out FILE: measure a virtual luminaire as setup A or B would.
// luxfield compare A B [--json]: relative RMSE, PSNR and maximum error of two images.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.h"
#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/camerasim.h"
#include "luxfield/acquire/setup.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {
namespace {

struct SimulateArgs {
  LuminaireOptions lum;
  std::string setup = "A", views = "41x41", dualWidth = "5.068mm", gap = "20mm";
  std::string sensorDistance = "35mm", sensor = "27.15mmx18.1mm", sensorRes = "150x100";
  std::string screenDistance = "750mm", screen = "1.2mx1.2m", screenRes = "300x300";
  std::string basis = "bellq", prefilter = "dual", integrator = "auto", out;
  bool snapPitch = false, idealFilter = false;
  double printDpi = 1016, accuracy = 0.005;
  int maxSamples = 4096;
  int64_t maxPhotons = int64_t{1} << 28;
  uint64_t seed = 1;
  bool noise = false, median = false;
  double fullWell = 40000, readNoise = 8, darkCurrent = 20;
  int bits = 12;
  double albedo = 0.8;
  std::string cameraDistance = "1m";
  // The camera simulator (--write-capture).
  std::string writeCapture, cameraRes, captureFormat = "png8", captureCameraDistance = "1.5m",
                                       tilt = "5deg";
  int exposures = 3, captureOversample = 2;
  double exposureRatio = 4, k1 = -0.06, k2 = 0.015, darkRate = 200, aperture = 8, iso = 100;
  bool noCaptureNoise = false, captureGrey = false;
  double blackLevel = 0;
  std::string writeReference, referenceIrradiance;
  // The error budget (--budget).
  bool budget = false, json = false;
  std::string evaluate;
  int evaluateRes = 300;
  double truthAccuracy = 0.005;
};

}  // namespace

// The planes the budget is judged on: --evaluate "250mm,1m" (far first or not: named by order of
// distance) or the luminaire's far plane and a quarter of it.
std::vector<EvaluationPlane> budgetPlanes(const Luminaire& lum, const std::string& evaluate,
                                          int res, double zS) {
  if (res < 8 || res > 4096) fail("--evaluate-res: {} is outside [8, 4096]", res);
  if (evaluate.empty()) return defaultEvaluationPlanes(lum, res, zS);
  std::vector<double> z;
  size_t start = 0;
  while (start <= evaluate.size()) {
    const size_t comma = evaluate.find(',', start);
    const std::string part =
        evaluate.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const double v = parsePositiveLength(part, "--evaluate");
    if (!(v > zS))
      fail("--evaluate: {} is not beyond S ({} from the front)", part, formatLength(zS));
    z.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (z.size() > 8) fail("--evaluate: at most 8 planes");
  std::sort(z.begin(), z.end());
  const BeamExtent beam = beamExtent(lum, zS, kCoverageQuantile);
  std::vector<EvaluationPlane> planes;
  for (size_t i = 0; i < z.size(); ++i)
    planes.push_back(evaluationPlane(lum,
                                     z.size() == 1       ? "plane"
                                     : i + 1 == z.size() ? "far"
                                     : i == 0            ? "near"
                                                         : fmt::format("plane {}", i + 1),
                                     z[i], res, beam, zS));
  return planes;
}

void printBudget(const ErrorBudget& b) {
  auto pct = [](double x) { return fmt::format("{:.3g} %", 100 * x); };
  std::printf(
      "error budget: relative RMSE of the luminance against the model's truth (%d simulation%s, "
      "%.0f s)\n",
      b.simulations, b.simulations == 1 ? "" : "s", b.seconds);
  std::printf("  %-16s %10s %12s %10s %10s %10s %10s\n", "plane", "total", "basis limit", "print",
              "noise", "sampling", "truth");
  for (const PlaneBudget& p : b.planes)
    std::printf("  %-16s %10s %12s %10s %10s %10s %10s\n",
                fmt::format("{} {}", p.name, formatLength(p.distance)).c_str(),
                pct(p.total).c_str(), pct(p.basisLimit).c_str(), pct(p.print).c_str(),
                pct(p.noise).c_str(), pct(p.sampling).c_str(), pct(p.truthError).c_str());
  std::printf(
      "  truncation: %s of the model's flux falls outside the measured views and windows; sampling "
      "error "
      "per view pixel %s (%s)\n",
      pct(b.truncation).c_str(), pct(b.samplingRelativeRmse).c_str(), b.integrator.c_str());
}

namespace {

// The simulation the flags ask for: the geometry through acquire/setup.h (its errors name the
// parameters, which the CLI shows as flags), then the simulator's settings.
SimulationSpec simulationFromArgs(const SimulateArgs& a) {
  const bool b = a.setup == "B";
  // The geometry from the flags (acquire/setup.h); its errors name the parameters, which the CLI
  // shows as flags.
  SetupRequest request;
  request.setup = b ? Setup::B : Setup::A;
  request.basis = a.basis;
  std::tie(request.viewsU, request.viewsV) = parseCountPair(a.views, "--views");
  request.dualWidth = parsePositiveLength(a.dualWidth, "--dual-width");
  request.gap = parsePositiveLength(a.gap, "--gap");
  request.distance = parsePositiveLength(b ? a.screenDistance : a.sensorDistance,
                                         b ? "--screen-distance" : "--sensor-distance");
  std::tie(request.windowWidth, request.windowHeight) =
      parseLengthPair(b ? a.screen : a.sensor, b ? "--screen" : "--sensor");
  std::tie(request.resX, request.resY) =
      parseCountPair(b ? a.screenRes : a.sensorRes, b ? "--screen-res" : "--sensor-res");
  request.snapPitch = a.snapPitch;
  std::vector<std::string> snapped;
  SimulationSpec spec = setupSimulation(request, &snapped);
  if (!quiet())
    for (const std::string& n : snapped) std::printf("--snap-pitch: %s\n", n.c_str());
  spec.prefilter = parsePrefilter(a.prefilter);
  spec.idealFilter = a.idealFilter;
  spec.printDpi = a.printDpi;
  spec.accuracy = a.accuracy;
  spec.integrator = parseIntegrator(a.integrator);
  spec.maxSamplesPerPixel = a.maxSamples;
  spec.maxPhotons = a.maxPhotons;
  spec.seed = a.seed;
  spec.noise = {a.noise, a.fullWell, a.readNoise, a.darkCurrent, a.bits, a.median};
  if (a.median && !a.noise) fail("--median: needs --noise");
  spec.screenAlbedo = a.albedo;
  spec.cameraDistance = parsePositiveLength(a.cameraDistance, "--camera-distance");

  return spec;
}

// --write-capture: the camera simulator photographs the measurement into a capture folder.
void writeCaptureFromArgs(const SimulateArgs& a, const Luminaire& lum, const SimulationSpec& spec) {
  CameraSimSpec cam;
  if (!a.cameraRes.empty())
    std::tie(cam.width, cam.height) = parseCountPair(a.cameraRes, "--camera-res");
  cam.oversample = a.captureOversample;
  cam.exposures = a.exposures;
  cam.ratio = a.exposureRatio;
  cam.format = a.captureFormat;
  cam.noise = !a.noCaptureNoise;
  cam.fullWell = a.fullWell;
  cam.readNoise = a.readNoise;
  cam.darkRate = a.darkRate;
  cam.aperture = a.aperture;
  cam.iso = a.iso;
  cam.cameraDistance = parsePositiveLength(a.captureCameraDistance, "--capture-camera-distance");
  cam.tilt = parseAngle(a.tilt, "--tilt");
  cam.k1 = a.k1;
  cam.k2 = a.k2;
  cam.seed = a.seed;
  cam.blackLevel = a.blackLevel;
  cam.channels = a.captureGrey ? 1 : 3;
  cam.referenceDir = a.writeReference;
  if (!a.referenceIrradiance.empty()) {
    cam.referenceIrradiance =
        parseQuantity(a.referenceIrradiance, "W/m^2", "--reference-irradiance");
    if (!(cam.referenceIrradiance > 0))
      fail("--reference-irradiance: must be positive, got '{}'", a.referenceIrradiance);
  }
  if (!a.writeReference.empty())
    checkNotAnInput(a.writeReference, {a.writeCapture}, "--write-reference");
  CameraSimReport cr;
  writeSimulatedCapture(lum, spec, cam, a.writeCapture, &cr);
  if (!quiet())
    std::printf(
        "wrote %s: capture folder of %d images and %d dark frames (%s, setup %s); simulation %.1f "
        "s, "
        "camera %.1f s; sampling error %.3g%%\n",
        a.writeCapture.c_str(), cr.images, cr.darkFrames, a.captureFormat.c_str(), a.setup.c_str(),
        cr.measureSeconds, cr.writeSeconds, 100 * cr.samplingError);
  if (!quiet() && !a.writeReference.empty())
    std::printf("wrote %s: reference photographs for `luxfield calibrate` (reference.json)\n",
                a.writeReference.c_str());
}

void printSimulateSummary(const SimulateArgs& a, const LightField& lf,
                          const SimulationReport& report,
                          const std::optional<ErrorBudget>& budget) {
  const LightFieldGeometry& g = lf.geometry();
  if (a.json) {
    nlohmann::json j = {{"out", a.out},
                        {"luminaire", a.lum.name},
                        {"setup", a.setup},
                        {"prefilter", a.prefilter},
                        {"views", {g.Nu, g.Nv}},
                        {"windowPixels", {g.W, g.H}},
                        {"integrator", lf.info().provenance["simulator"]["integrator"]},
                        {"samplingRelativeRmse", report.relativeError},
                        {"photons", report.photons},
                        {"samplesPerPixel", report.samplesPerPixel},
                        {"seconds", report.seconds}};
    if (budget) j["budget"] = budget->toJson();
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (!quiet() && report.exact)
    std::printf(
        "wrote %s: %s, setup %s, %s prefilter, %d x %d views of %d x %d pixels; exact integral, "
        "estimated error %.3g%% relative RMSE (the same integral on pixels split 4 x 4; Monte "
        "Carlo on %d "
        "pixels differs by %.3g%%, its own noise %.3g%%)%s, %.1f s\n",
        a.out.c_str(), a.lum.name.c_str(), a.setup.c_str(), a.prefilter.c_str(), g.Nu, g.Nv, g.W,
        g.H, 100 * report.relativeError, report.checkPixels, 100 * report.checkDifference,
        100 * report.checkNoise,
        report.relativeError > a.accuracy ? "; above the target: use --integrator mc" : "",
        report.seconds);
  else if (!quiet() && report.photons > 0)
    std::printf(
        "wrote %s: %s, setup %s, %s prefilter, %d x %d views of %d x %d pixels; forward photons, "
        "sampling "
        "error %.3g%% relative RMSE (%lld photons%s), %.1f s\n",
        a.out.c_str(), a.lum.name.c_str(), a.setup.c_str(), a.prefilter.c_str(), g.Nu, g.Nv, g.W,
        g.H, 100 * report.relativeError, static_cast<long long>(report.photons),
        report.relativeError > a.accuracy ? "; above the target: raise --max-photons" : "",
        report.seconds);
  else if (!quiet())
    std::printf(
        "wrote %s: %s, setup %s, %s prefilter, %d x %d views of %d x %d pixels; sampling error "
        "%.3g%% relative RMSE (%d samples per pixel%s), %.1f s\n",
        a.out.c_str(), a.lum.name.c_str(), a.setup.c_str(), a.prefilter.c_str(), g.Nu, g.Nv, g.W,
        g.H, 100 * report.relativeError, report.samplesPerPixel,
        report.relativeError > a.accuracy ? "; above the target: raise --max-samples" : "",
        report.seconds);
  if (budget && !quiet()) printBudget(*budget);
}

void runSimulate(const SimulateArgs& a) {
  if (a.out.empty() && a.writeCapture.empty())
    fail("simulate: --out FILE (or --write-capture DIR) is required");
  if (!a.out.empty()) checkLightFieldOutput(a.out);
  if (a.lum.name.empty()) fail("simulate: --luminaire NAME is required");
  if (a.setup != "A" && a.setup != "B") fail("--setup: A or B, got '{}'", a.setup);
  SimulationSpec spec = simulationFromArgs(a);
  const LightFieldGeometry& g = spec.geometry;
  const auto lum = makeLuminaire(a.lum.name, a.lum.params());
  if (!a.writeCapture.empty()) {
    writeCaptureFromArgs(a, *lum, spec);
    if (a.out.empty()) return;
  }
  // The budget's planes are checked before any work, and the budget computed before the file is
  // written: a failure leaves no output.
  std::vector<EvaluationPlane> planes;
  if (a.budget)
    planes = budgetPlanes(*lum, a.evaluate, a.evaluateRes, g.zS);
  else if (!a.evaluate.empty())
    fail("--evaluate: needs --budget");
  SimulationReport report;
  const LightField lf = simulate(*lum, spec, &report);
  std::optional<ErrorBudget> budget;
  if (a.budget) {
    BudgetOptions bo;
    bo.truthAccuracy = a.truthAccuracy;
    budget = errorBudget(*lum, spec, lf, planes, bo);
  }
  writeLightField(a.out, lf);
  printSimulateSummary(a, lf, report, budget);
}

struct CompareArgs {
  std::string a, b;
  bool json = false, luminance = false;
  double beam = 0;  // > 0: only the box where B's luminance is above this share of its peak
  // A light field against a virtual luminaire's truth (--luminaire).
  LuminaireOptions lum;
  std::string evaluate;
  int evaluateRes = 300;
  double truthAccuracy = 0.005;
};

// compare LF.lf.exr --luminaire NAME: the light field's error on the evaluation planes and, when
// its provenance holds the simulation that made it from this model, the whole error budget.
void runCompareLuminaire(const CompareArgs& c) {
  if (!c.b.empty()) fail("compare --luminaire: give one light field, not two files");
  const LightField lf = readLightField(c.a);
  const auto lum = makeLuminaire(c.lum.name, c.lum.params());
  const std::vector<EvaluationPlane> planes =
      budgetPlanes(*lum, c.evaluate, c.evaluateRes, lf.geometry().zS);
  const nlohmann::json& prov = lf.info().provenance;
  SimulationSpec spec;
  spec.geometry = lf.geometry();
  spec.basis = lf.info().basis;
  spec.prefilter = lf.info().prefilter;
  BudgetOptions bo;
  bo.truthAccuracy = c.truthAccuracy;
  bo.parts = false;
  const bool same = prov.contains("simulator") && prov["simulator"].contains("spec") &&
                    prov.value("luminaire", "") == lum->name() &&
                    prov.value("luminaireParameters", nlohmann::json()) == lum->parameters();
  if (same) {
    spec = simulationSpecFromJson(prov["simulator"]["spec"], lf.geometry());
    bo.parts = true;
  }
  const ErrorBudget b = errorBudget(*lum, spec, lf, planes, bo);
  if (c.json) {
    nlohmann::json j = b.toJson();
    j["lightField"] = c.a;
    j["luminaire"] = lum->name();
    j["parts"] = same;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (!same)
    std::printf(
        "%s was not simulated from this %s with these parameters: total and truncation only\n",
        c.a.c_str(), lum->name().c_str());
  printBudget(b);
}

// Y = 0.2126 R + 0.7152 G + 0.0722 B of an RGB image (one channel), the image itself otherwise.
Image luminanceOf(const Image& img, const std::string& name) {
  if (img.channels() < 3)
    fail("compare --luminance: {} has {} channels, not RGB", name, img.channels());
  return luminanceImage(img);
}

void runCompare(const CompareArgs& c) {
  if (!c.lum.name.empty()) return runCompareLuminaire(c);
  if (c.b.empty()) fail("compare: two images A B (or a light field and --luminaire NAME)");
  Image A = readImage(c.a), B = readImage(c.b);
  if (c.luminance) {
    A = luminanceOf(A, c.a);
    B = luminanceOf(B, c.b);
  }
  if (A.width() != B.width() || A.height() != B.height() || A.channels() != B.channels())
    fail("compare: {} is {}x{}x{} but {} is {}x{}x{}", c.a, A.width(), A.height(), A.channels(),
         c.b, B.width(), B.height(), B.channels());
  std::optional<PixelBox> box;
  double outside = 0;
  if (c.beam > 0) {
    box = beamBox(B, c.beam);
    if (box->empty()) fail("compare --beam: {} is black", c.b);
    outside = luminanceShareOutside(B, *box);
    A = crop(A, *box);
    B = crop(B, *box);
  }
  const ImageComparison m = compareImages(A, B);
  if (c.json) {
    nlohmann::json j = {
        {"a", c.a},
        {"b", c.b},
        {"relativeRmse", m.relativeRmse},
        {"psnr", std::isfinite(m.psnr) ? nlohmann::json(m.psnr) : nlohmann::json("inf")},
        {"maxError", m.maxError},
        {"peak", m.peak}};
    if (box)
      j["beam"] = {{"fraction", c.beam},
                   {"box", {box->x0, box->y0, box->x1, box->y1}},
                   {"luminanceOutside", outside}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("relative RMSE %.6g  PSNR %.2f dB  max error %.6g (reference peak %.6g)\n",
              m.relativeRmse, m.psnr, m.maxError, m.peak);
  if (box)
    std::printf(
        "in the beam: pixels [%d, %d) x [%d, %d) of B, where it is brighter than %.3g of its peak; "
        "%.2f %% of B's "
        "luminance lies outside\n",
        box->x0, box->x1, box->y0, box->y1, c.beam, 100 * outside);
}

}  // namespace

namespace {

// A parameter's value as `luminaires` prints it: lengths with their unit (the keys that name one),
// numbers, text and pairs as they are.
std::string parameterText(const std::string& key, const nlohmann::json& v) {
  static const char* kLengths[] = {"radius",   "length", "width", "height",   "thickness", "offset",
                                   "distance", "size",   "slot",  "aperture", "focus",     "-z"};
  if (v.is_number()) {
    for (const char* l : kLengths)
      if (key.ends_with(l)) return formatLength(v.get<double>());
    return fmt::format("{:g}", v.get<double>());
  }
  if (v.is_array() && v.size() == 2) return fmt::format("{} x {}", v[0].dump(), v[1].dump());
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// A luminaire's line, its parameters (settable: --param key=value) and the values derived from
// them (a key the model does not take).
void printLuminaire(const LuminaireEntry& e, const nlohmann::json& params) {
  std::printf("%-16s %s\n", e.name.c_str(), e.description.c_str());
  std::string settable, derived;
  const std::vector<std::string> names = luminaireParameterNames(e);
  for (auto it = params.begin(); it != params.end(); ++it) {
    const bool takes = std::find(names.begin(), names.end(), it.key()) != names.end();
    std::string& list = takes ? settable : derived;
    list += fmt::format("{}{} {}", list.empty() ? "" : ", ", it.key(),
                        parameterText(it.key(), it.value()));
  }
  std::printf("%-16s parameters: %s\n", "", settable.c_str());
  if (!derived.empty()) std::printf("%-16s derived:    %s\n", "", derived.c_str());
}

void addLuminairesCommand(CLI::App& app) {
  CLI::App* cmd =
      app.add_subcommand("luminaires", "List the virtual luminaires and their parameters");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "Print as JSON");
  cmd->callback([json] {
    nlohmann::json all = nlohmann::json::array();
    for (const LuminaireEntry& e : luminaireRegistry()) {
      const auto lum = e.make(nlohmann::json::object());
      const Color flux = lum->totalFlux();
      all.push_back({{"name", e.name},
                     {"description", e.description},
                     {"parameters", lum->parameters()},
                     {"totalFlux", flux}});
      if (!*json) printLuminaire(e, lum->parameters());
    }
    if (*json) std::printf("%s\n", all.dump(2).c_str());
  });
}

// The measurement's geometry (acquire/setup.h's SetupRequest).
void addSimulateGeometryOptions(CLI::App* cmd, SimulateArgs* a) {
  cmd->add_option("--setup", a->setup, "A (camera with the filter as lens) or B (screen + camera)")
      ->capture_default_str();
  cmd->add_option("--views", a->views, "View grid")->capture_default_str();
  cmd->add_option("--dual-width", a->dualWidth,
                  "Width of the dual filter (grid step = width / 4 for bellq)")
      ->capture_default_str();
  cmd->add_option("--gap", a->gap, "zS: front reference plane to S")->capture_default_str();
  cmd->add_option("--sensor-distance", a->sensorDistance, "Setup A: S to the sensor")
      ->capture_default_str();
  cmd->add_option("--sensor", a->sensor, "Setup A: sensor size")->capture_default_str();
  cmd->add_option("--sensor-res", a->sensorRes, "Setup A: output pixels")->capture_default_str();
  cmd->add_option("--screen-distance", a->screenDistance, "Setup B: S to the screen")
      ->capture_default_str();
  cmd->add_option("--screen", a->screen, "Setup B: screen window size")->capture_default_str();
  cmd->add_option("--screen-res", a->screenRes, "Setup B: output pixels")->capture_default_str();
  cmd->add_flag("--snap-pitch", a->snapPitch,
                "Adjust the pixel pitch so one grid step is a whole number of pixels");
}

// The simulator's settings and the sensor's noise.
void addSimulatorOptions(CLI::App* cmd, SimulateArgs* a) {
  cmd->add_option("--basis", a->basis, "Reconstruction basis (hat for the quadrilinear baselines)")
      ->capture_default_str();
  cmd->add_option("--prefilter", a->prefilter, "dual, box or pinhole")->capture_default_str();
  cmd->add_flag("--ideal-filter", a->idealFilter,
                "dual: the exact signed filter instead of the printed slides");
  cmd->add_option("--print-dpi", a->printDpi, "dual: print resolution of the slides")
      ->capture_default_str();
  cmd->add_option("--accuracy", a->accuracy, "Target relative RMSE of the sampling")
      ->capture_default_str();
  cmd->add_option(
         "--integrator", a->integrator,
         "auto (exact where it exists: the slide projector; mc otherwise), exact, mc (backward "
         "Monte "
         "Carlo per pixel) or forward (the model's photons splatted into every view they pass)")
      ->capture_default_str();
  cmd->add_option("--max-samples", a->maxSamples, "Sample limit per pixel")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 24));
  cmd->add_option("--max-photons", a->maxPhotons, "forward: photon limit")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, static_cast<int64_t>(kMaxStreamedPhotons)));
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->add_flag("--noise", a->noise, "Add sensor noise (shot, dark current, read noise, ADC)");
  cmd->add_option("--full-well", a->fullWell, "Noise: electrons at saturation")
      ->capture_default_str();
  cmd->add_option("--read-noise", a->readNoise, "Noise: read noise, electrons RMS")
      ->capture_default_str();
  cmd->add_option("--dark-current", a->darkCurrent, "Noise: dark electrons per exposure")
      ->capture_default_str();
  cmd->add_option("--bits", a->bits, "Noise: ADC bit depth")->capture_default_str();
  cmd->add_flag("--median", a->median, "Noise, setup B: 5x5 median filter");
  cmd->add_option("--albedo", a->albedo, "Setup B: screen albedo")->capture_default_str();
  cmd->add_option("--camera-distance", a->cameraDistance, "Setup B: camera above the screen")
      ->capture_default_str();
}

// The camera simulator (--write-capture) and its options, which need it.
void addCameraSimulatorOptions(CLI::App* cmd, SimulateArgs* a) {
  CLI::Option* writeCapture = cmd->add_option(
      "--write-capture", a->writeCapture,
      "Camera simulator: write a capture folder (new or empty) for `luxfield process`");
  cmd->add_option("--camera-res", a->cameraRes,
                  "Capture: camera pixels (default A: output x oversample, B: 2000x2000)");
  cmd->add_option("--capture-oversample", a->captureOversample,
                  "Capture: simulated irradiance resolution / output")
      ->capture_default_str();
  cmd->add_option("--exposures", a->exposures, "Capture: bracketed exposures per slide")
      ->capture_default_str();
  cmd->add_option("--exposure-ratio", a->exposureRatio,
                  "Capture: ratio between successive exposures")
      ->capture_default_str();
  cmd->add_option("--capture-format", a->captureFormat,
                  "Capture: png8 (nonlinear response), png16, tiff16 or exr (linear)")
      ->capture_default_str();
  cmd->add_flag("--no-capture-noise", a->noCaptureNoise, "Capture: no shot, read or dark noise");
  cmd->add_flag("--capture-grey", a->captureGrey,
                "Capture: a grey camera (1 channel) instead of RGB");
  cmd->add_option(
         "--black-level", a->blackLevel,
         "Capture: the code of no light (8-bit codes for png8, 16-bit codes, the value for exr)")
      ->capture_default_str();
  cmd->add_option("--write-reference", a->writeReference,
                  "Capture: also photograph a uniform reference irradiance into this folder (new "
                  "or empty) for `luxfield calibrate`");
  cmd->add_option("--reference-irradiance", a->referenceIrradiance,
                  "Capture: the reference's irradiance on the sensor (A) or screen (B), e.g. "
                  "2.5W/m^2 (default: a quarter of the capture's brightest)");
  cmd->add_option("--dark-rate", a->darkRate, "Capture: dark current, electrons per second")
      ->capture_default_str();
  cmd->add_option("--f-number", a->aperture, "Capture: the camera lens's f-number")
      ->capture_default_str();
  cmd->add_option("--iso", a->iso, "Capture: ISO")->capture_default_str();
  cmd->add_option("--capture-camera-distance", a->captureCameraDistance,
                  "Capture, setup B: camera in front of the screen")
      ->capture_default_str();
  cmd->add_option("--tilt", a->tilt, "Capture, setup B: camera tilt")->capture_default_str();
  cmd->add_option("--k1", a->k1, "Capture, setup B: radial distortion k1")->capture_default_str();
  cmd->add_option("--k2", a->k2, "Capture, setup B: radial distortion k2")->capture_default_str();
  // The camera's options mean nothing without the capture they describe: an error, not ignored.
  for (const char* name :
       {"--camera-res", "--capture-oversample", "--exposures", "--exposure-ratio",
        "--capture-format", "--no-capture-noise", "--capture-grey", "--black-level",
        "--write-reference", "--dark-rate", "--f-number", "--iso", "--capture-camera-distance",
        "--tilt", "--k1", "--k2"})
    cmd->get_option(name)->needs(writeCapture);
  cmd->get_option("--reference-irradiance")->needs(cmd->get_option("--write-reference"));
}

void addSimulateCommand(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Measure a virtual luminaire in setup A or B");
  addLuminaireOptions(
      cmd, a->lum,
      "The luminaire to measure (slide-projector, maglite, led-flashlight, bike-light)");
  addSimulateGeometryOptions(cmd, a.get());
  addSimulatorOptions(cmd, a.get());
  cmd->add_option("--out", a->out, "Light field file (.exr)");
  cmd->add_flag("--budget", a->budget,
                "Error budget against the model's truth: total, basis limit, print, noise, "
                "sampling, truncation (docs/ACCURACY.md)");
  cmd->add_option("--evaluate", a->evaluate,
                  "--budget: planes, e.g. 250mm,1m (default: the far plane and a quarter)");
  cmd->add_option("--evaluate-res", a->evaluateRes, "--budget: evaluation pixels across each plane")
      ->capture_default_str();
  cmd->add_option("--truth-accuracy", a->truthAccuracy,
                  "--budget: relative RMSE of the ground truth")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print the summary (and budget) as JSON");
  addCameraSimulatorOptions(cmd, a.get());
  cmd->callback([a] { runSimulate(*a); });
}

void addCompareCommand(CLI::App& app) {
  auto c = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Relative RMSE (||A-B|| / ||B||), PSNR and max error of two images");
  cmd->add_option("a", c->a, "Image A (.exr, .pfm, .png), or a light field with --luminaire")
      ->required();
  cmd->add_option("b", c->b, "Image B, the reference (not with --luminaire)");
  cmd->add_flag("--json", c->json, "Print as JSON");
  addLuminaireOptions(
      cmd, c->lum,
      "A is a light field: compare it with this virtual luminaire's truth (error budget)");
  cmd->add_option("--evaluate", c->evaluate,
                  "--luminaire: planes, e.g. 250mm,1m (default: the far plane and a quarter)");
  cmd->add_option("--evaluate-res", c->evaluateRes,
                  "--luminaire: evaluation pixels across each plane")
      ->capture_default_str();
  cmd->add_option("--truth-accuracy", c->truthAccuracy,
                  "--luminaire: relative RMSE of the ground truth")
      ->capture_default_str();
  cmd->add_flag("--luminance", c->luminance,
                "Compare the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B only");
  cmd->add_option("--beam", c->beam,
                  "Compare only the box where B's luminance is above this share of its peak (e.g. "
                  "0.02, the planner's beam)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->callback([c] { runCompare(*c); });
}

}  // namespace

void addAcquireCommands(CLI::App& app) {
  addLuminairesCommand(app);
  addSimulateCommand(app);
  addCompareCommand(app);
}

}  // namespace luxfield::cli
