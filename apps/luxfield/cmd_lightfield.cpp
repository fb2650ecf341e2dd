// luxfield info FILE [--json]; luxfield project FILE ...; luxfield synth ... --out FILE
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/photometry/eulumdat.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {

nlohmann::json infoJson(const LightField& lf, const std::string& file) {
  const LightFieldGeometry& g = lf.geometry();
  const auto flux = lf.totalFlux();
  size_t negative = 0, count = 0;
  double peak = 0, lowest = 0;
  for (size_t i = 0; i < g.viewCount() * g.pixelsPerView(); ++i) {
    const Color e = lf.coefficient(i);
    for (size_t c = 0; c < 3; ++c) {
      negative += e[c] < 0;
      peak = std::max(peak, std::abs(e[c]));
      lowest = std::min(lowest, e[c]);
    }
    count += 3;
  }
  nlohmann::json j = lightFieldHeader(lf);
  j["file"] = file;
  j["summary"] = {
      {"views", {g.Nu, g.Nv}},
      {"window", {g.W, g.H}},
      {"spacing", {g.du, g.dv}},
      {"pitch", {g.ds, g.dt}},
      {"shift", {g.sw, g.sh}},
      {"zS", g.zS},
      {"d", g.d},
      {"globalGrid", {g.globalWidth(), g.globalHeight()}},
      {"basis", lf.info().basis},
      {"prefilter", toString(lf.info().prefilter)},
      {"totalFlux", flux},
      {"totalFluxUnit", lf.info().unit.ends_with("/m^2")
                            ? lf.info().unit.substr(0, lf.info().unit.size() - 4)
                            : lf.info().unit + " m^2"},
      {"memoryBytes", lf.memoryBytes()},
      {"storage", toString(lf.storageKind())},
      {"coefficients", toString(lf.info().coefficients)},
      {"negativeShare", count ? static_cast<double>(negative) / static_cast<double>(count) : 0.0},
      {"mostNegative", peak > 0 ? lowest / peak : 0.0},
  };
  return j;
}

namespace {

struct InfoArgs {
  std::string file, storage = "float32";
  bool json = false;
  uint64_t rays = 2000000;  // a light field's photometric summary (0: none)
};

void runInfo(const InfoArgs& a) {
  const InputKind kind = inputKind(a.file);
  if (kind == InputKind::RayFile) return printRaysInfo(a.file, a.json);
  if (kind == InputKind::Ies) return printIesInfo(a.file, a.json);
  if (kind == InputKind::Eulumdat) return printLdtInfo(a.file, a.json);
  const LightField lf = readLightField(a.file, parseStorageKind(a.storage));
  nlohmann::json j = infoJson(lf, a.file);
  std::optional<PhotometricSummary> summary;
  if (a.rays > 0) {
    double binDegrees = 0;
    summary = lightFieldPhotometry(a.file, a.rays, &binDegrees);
    j["photometry"] = summary->toJson();
    j["photometry"]["binDegrees"] = binDegrees;
  }
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  const LightFieldGeometry& g = lf.geometry();
  const auto flux = lf.totalFlux();
  std::printf("%s\n", a.file.c_str());
  if (!lf.info().description.empty()) std::printf("  %s\n", lf.info().description.c_str());
  std::printf("  views       %d x %d, spacing %s x %s on S (zS = %s)\n", g.Nu, g.Nv,
              formatLength(g.du).c_str(), formatLength(g.dv).c_str(), formatLength(g.zS).c_str());
  std::printf("  window      %d x %d pixels of %s x %s on M (d = %s), shift %d x %d px per view\n",
              g.W, g.H, formatLength(g.ds).c_str(), formatLength(g.dt).c_str(),
              formatLength(g.d).c_str(), g.sw, g.sh);
  std::printf("  basis       %s (dual: %s), prefilter %s\n", lf.info().basis.c_str(),
              toString(lf.info().dualSpec.criterion).c_str(),
              toString(lf.info().prefilter).c_str());
  // A synthetic field's irradiance has no physical unit ("relative"): its flux is in that unit
  // times m^2, comparable only with itself and its projections.
  const bool relative = lf.info().unit == "relative";
  std::printf("  total flux  %.6g %.6g %.6g %s (Eq. 10)%s\n", flux[0], flux[1], flux[2],
              j["summary"]["totalFluxUnit"].get<std::string>().c_str(),
              relative ? "; relative: a synthetic field's irradiance has no physical unit" : "");
  std::printf("  memory      %.1f MiB as %s\n", static_cast<double>(lf.memoryBytes()) / (1 << 20),
              toString(lf.storageKind()).c_str());
  std::printf(
      "  coefficients %s, %.3g %% negative (the most negative %.3g %% of the peak); consumers read "
      "the "
      "non-negative field by default (--reconstruction)\n",
      toString(lf.info().coefficients).c_str(), 100 * j["summary"]["negativeShare"].get<double>(),
      100 * j["summary"]["mostNegative"].get<double>());
  if (summary) printSummary(*summary);
}

struct ProjectArgs {
  std::string file, out, distance = "750mm", size = "1.2mx1.2m", res = "256x256", method = "exact";
  std::string centre = "0mx0m";
  std::string storage = "float32";
  int quadrature = 3, supersample = 2;
  double exposure = 0;
  bool noClamp = false;
  std::string reconstruction;  // empty: nonnegative, or signed with --no-clamp
  std::string preview;         // also write a tone-mapped PNG
  std::string counts;          // ray files: the rays per pixel (EXR)
  // Ground truth from a luminaire model instead of a light field file.
  LuminaireOptions lum;
  double accuracy = 0.005;
  int maxSamples = 1 << 16;
  int64_t maxPhotons = int64_t{1} << 30;
  std::string groundTruth = "forward";
  uint64_t seed = 1;
};

// --luminaire: the model's ground truth on the plane.
void projectGroundTruth(const ProjectArgs& a, const ProjectionSpec& p) {
  const auto lum = makeLuminaire(a.lum.name, a.lum.params());
  GroundTruthSpec spec;
  spec.plane = p;
  if (!(a.accuracy > 0) || a.accuracy > 1)
    fail("--accuracy: a relative RMSE in (0, 1], got {}", a.accuracy);
  spec.targetRelativeRmse = a.accuracy;
  spec.maxSamplesPerPixel = a.maxSamples;
  spec.minSamplesPerPixel = std::min(64, a.maxSamples);
  spec.seed = a.seed;
  spec.method = parseGroundTruthMethod(a.groundTruth);
  if (a.maxPhotons < 8) fail("--max-photons: at least 8, got {}", a.maxPhotons);
  spec.maxPhotons = a.maxPhotons;
  spec.minPhotons = std::min<int64_t>(spec.minPhotons, a.maxPhotons);
  const GroundTruthResult gt = projectLuminaire(*lum, spec);
  writeProjection(a.out, gt.irradiance, a.exposure);
  if (!a.preview.empty()) writeProjection(a.preview, gt.irradiance, a.exposure);
  if (!quiet())
    std::printf(
        "wrote %s: %dx%d ground-truth irradiance of %s on z = %s (%s x %s), %s; estimated relative "
        "RMSE %.3g%% with %lld %s%s\n",
        a.out.c_str(), p.resX, p.resY, a.lum.name.c_str(), formatLength(p.distance).c_str(),
        formatLength(p.width).c_str(), formatLength(p.height).c_str(), a.groundTruth.c_str(),
        100 * gt.relativeRmse, static_cast<long long>(gt.samples),
        spec.method == GroundTruthMethod::Forward ? "photons" : "samples per pixel",
        gt.relativeRmse > a.accuracy ? " (limit reached: above the target)" : "");
}

// A ray file: every ray propagated straight to the plane, binned with its flux.
void projectRayFile(const ProjectArgs& a, const ProjectionSpec& p) {
  if (!a.counts.empty()) {
    checkOutputFile(a.counts);
    if (lowerExtension(a.counts) != ".exr") fail("--counts: {} must be an .exr", a.counts);
  }
  const RaySet set = readTm25(a.file);
  const RayProjection rp = projectRays(set.rayList(), p);
  OutputBatch batch;
  writeProjection(batch.stage(a.out), rp.irradiance, a.exposure);
  if (!a.preview.empty()) writeProjection(batch.stage(a.preview), rp.irradiance, a.exposure);
  if (!a.counts.empty()) writeImage(batch.stage(a.counts), rp.counts);
  batch.commitAll();
  if (!quiet())
    std::printf(
        "wrote %s: %dx%d irradiance (%s/m^2, %s) of the %llu rays of %s on z = %s (%s x %s): %lld "
        "rays on "
        "it, %g to %g (median) per lit pixel; estimated relative RMSE %.3g%% (the rays' own "
        "noise)\n",
        a.out.c_str(), p.resX, p.resY, rayFluxUnit(set).c_str(),
        set.header.radiantFluxFlag ? "radiometric" : "photometric",
        static_cast<unsigned long long>(set.size()), a.file.c_str(),
        formatLength(p.distance).c_str(), formatLength(p.width).c_str(),
        formatLength(p.height).c_str(), static_cast<long long>(rp.raysOnPlane), rp.minRaysLit,
        rp.medianRaysLit, 100 * rp.relativeNoise);
}

// An IES file: a far-field point light at the file's photometric centre, I cos / r^2.
void projectIesFile(const ProjectArgs& a, const ProjectionSpec& p) {
  const Image img = projectIes(readFarField(a.file), p);
  writeProjection(a.out, img, a.exposure);
  if (!a.preview.empty()) writeProjection(a.preview, img, a.exposure);
  if (!quiet())
    std::printf(
        "wrote %s: %dx%d illuminance (lx) of the far-field point light %s on z = %s (%s x %s)\n",
        a.out.c_str(), p.resX, p.resY, a.file.c_str(), formatLength(p.distance).c_str(),
        formatLength(p.width).c_str(), formatLength(p.height).c_str());
}

// A light field, in the reconstruction asked for.
void projectLightFieldFile(const ProjectArgs& a, ProjectionSpec p) {
  const FieldReconstruction r = parseReconstructionOption(
      a.reconstruction.empty() ? (a.noClamp ? "signed" : "nonnegative") : a.reconstruction, false);
  // Signed keeps negative irradiance; clamped clamps it at 0 (unless --no-clamp); the non-negative
  // field has none.
  p.clamp = r == FieldReconstruction::Clamped && !a.noClamp;
  const LightField lf = readLightField(a.file, parseStorageKind(a.storage), r);
  const Image img = project(lf, p);
  writeProjection(a.out, img, a.exposure);
  if (!a.preview.empty()) writeProjection(a.preview, img, a.exposure);
  if (quiet()) return;
  double sum = 0;
  for (size_t i = 0; i < img.data().size(); i += 3) sum += img.data()[i];
  const double captured = sum * (p.width / p.resX) * (p.height / p.resY);
  std::printf(
      "wrote %s: %dx%d irradiance on z = %s (%s x %s), %s reconstruction of the %s field; flux "
      "through it "
      "%.6g of %.6g total (channel 0)\n",
      a.out.c_str(), p.resX, p.resY, formatLength(p.distance).c_str(),
      formatLength(p.width).c_str(), formatLength(p.height).c_str(), a.method.c_str(),
      toString(r).c_str(), captured, lf.totalFlux()[0]);
}

void runProject(const ProjectArgs& a) {
  checkOutputFile(a.out);
  if (!a.preview.empty()) {
    checkOutputFile(a.preview);
    if (fs::path(a.preview).extension() != ".png") fail("--preview: {} must be a .png", a.preview);
  }
  if (a.file.empty() == a.lum.name.empty())
    fail("project: give either a light field FILE or --luminaire NAME");
  checkNotAnInput(a.out, {a.file});
  if (!a.preview.empty()) checkNotAnInput(a.preview, {a.file, a.out}, "preview");
  if (!a.counts.empty()) checkNotAnInput(a.counts, {a.file, a.out, a.preview}, "counts");
  ProjectionSpec p;
  p.distance = parseLength(a.distance, "--distance");
  // One length is a square plane (as Python's project takes it), two are width x height.
  if (a.size.find('x') == std::string::npos)
    p.width = p.height = parseLength(a.size, "--size");
  else
    std::tie(p.width, p.height) = parseLengthPair(a.size, "--size");
  std::tie(p.resX, p.resY) = parseCountPair(a.res, "--res");
  const auto cx = a.centre.find('x');
  if (cx == std::string::npos) fail("--centre: write XxY with units, e.g. 10mmx0mm");
  p.centre = {parseLength(a.centre.substr(0, cx), "--centre"),
              parseLength(a.centre.substr(cx + 1), "--centre")};
  p.method = parseReconstruction(a.method);
  p.quadrature = a.quadrature;
  p.supersample = a.supersample;
  p.clamp = !a.noClamp;
  if (!a.lum.name.empty()) return projectGroundTruth(a, p);
  if (a.lum.anyModelOption()) fail("project: model options need --luminaire");
  const InputKind kind = inputKind(a.file);
  if (!a.counts.empty() && kind != InputKind::RayFile) fail("--counts: only for a ray file");
  if (kind == InputKind::RayFile) return projectRayFile(a, p);
  if (kind == InputKind::Ies || kind == InputKind::Eulumdat) return projectIesFile(a, p);
  projectLightFieldFile(a, p);
}

struct SynthArgs {
  std::string out, views = "9x9", spacing = "1mm", window = "60x60", pitch = "0.25mm";
  std::string gap = "20mm", distance = "35mm", aperture = "3mm", tilt = "0x0";
  std::string basis = "bellq", storage = "float32";
  double spread = 0.08;
  bool fixedWindow = false;
};

// --window: pixels per view ("60x60"), or the window's size on M ("15mmx15mm"), a whole number of
// pixels of --pitch.
std::pair<int, int> windowPixels(const std::string& text, double pitch) {
  if (text.find_first_of("abcdefghijklmnopqrstuvwyz") == std::string::npos)
    return parseCountPair(text, "--window");
  const auto [w, h] = parseLengthPair(text, "--window");
  const auto pixels = [&](double size) {
    const double n = size / pitch;
    if (!(n >= 1 && n <= kMaxImageSide) || std::abs(n - std::round(n)) > 1e-6 * n)
      fail("--window: {} is {:.6g} pixels of --pitch {}, not a whole number", text, n,
           formatLength(pitch));
    return static_cast<int>(std::lround(n));
  };
  return {pixels(w), pixels(h)};
}

void runSynth(const SynthArgs& a) {
  checkLightFieldOutput(a.out);
  LightFieldGeometry g;
  std::tie(g.Nu, g.Nv) = parseCountPair(a.views, "--views");
  g.du = g.dv = parsePositiveLength(a.spacing, "--spacing");
  g.ds = g.dt = parsePositiveLength(a.pitch, "--pitch");
  std::tie(g.W, g.H) = windowPixels(a.window, g.ds);
  g.zS = parsePositiveLength(a.gap, "--gap");
  g.d = parsePositiveLength(a.distance, "--sensor-distance");
  if (!a.fixedWindow) setMovingWindow(g);
  const auto tx = a.tilt.find('x');
  if (tx == std::string::npos) fail("--tilt: write XxY in radians, e.g. 0.05x0");
  const double tiltX = parseNumber(a.tilt.substr(0, tx), "--tilt"),
               tiltY = parseNumber(a.tilt.substr(tx + 1), "--tilt");
  if (!(a.spread > 0)) fail("--spread: must be positive radians, got {}", a.spread);
  LightFieldInfo info;
  info.basis = a.basis;
  info.dualSpec = makeBasis(a.basis).defaultDualSpec();
  info.unit = "relative";
  info.description = "synthetic beam in the span of the basis (ground truth known exactly)";
  info.provenance = {{"generator", "luxfield synth"},
                     {"aperture", a.aperture},
                     {"spread", a.spread},
                     {"tilt", {tiltX, tiltY}}};
  const LightField lf = makeSpanLightField(
      g, info,
      beamCoefficients(parsePositiveLength(a.aperture, "--aperture"), a.spread, g.d, tiltX, tiltY),
      parseStorageKind(a.storage));
  writeLightField(a.out, lf);
  if (!quiet())
    std::printf("wrote %s: %d x %d views of %d x %d pixels\n", a.out.c_str(), g.Nu, g.Nv, g.W, g.H);
}

}  // namespace

namespace {

void addInfoCommand(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "info",
      "Summarise a light field, TM-25 ray file, IES or EULUMDAT file (recognised by content), "
      "with its photometric summary");
  cmd->add_option("file", a->file,
                  "Light field (.exr), TM-25 ray file (.tm25, .TM25RAY, .ray), LM-63 file (.ies) "
                  "or EULUMDAT file (.ldt)")
      ->required();
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->add_option("--rays", a->rays,
                  "A light field's photometric summary: photons binned into its far field (0: "
                  "no summary)")
      ->capture_default_str()
      ->check(CLI::Range(uint64_t{0}, kMaxStreamedPhotons));
  cmd->add_option("--storage", a->storage,
                  "Hold the data as float32, half, rgbe or auto (half) (memory reported)")
      ->capture_default_str();
  cmd->callback([a] { runInfo(*a); });
}

void addProjectCommand(CLI::App& app) {
  auto a = std::make_shared<ProjectArgs>();
  CLI::App* cmd =
      app.add_subcommand("project", "Irradiance of a light field on a plane parallel to S");
  cmd->add_option("file", a->file,
                  "Light field (.exr), TM-25 ray file (the rays binned) or far-field IES file; "
                  "or use --luminaire");
  addLuminaireOptions(cmd, a->lum, "Ground truth straight from a luminaire model instead");
  cmd->add_option("--accuracy", a->accuracy, "Ground truth: target relative RMSE")
      ->capture_default_str();
  cmd->add_option("--ground-truth", a->groundTruth,
                  "Ground truth estimator: forward (photons) or backward (traced radiance)")
      ->capture_default_str();
  cmd->add_option("--max-samples", a->maxSamples, "Backward ground truth: sample limit per pixel")
      ->capture_default_str();
  cmd->add_option("--max-photons", a->maxPhotons, "Forward ground truth: photon limit")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Ground truth: random seed")->capture_default_str();
  cmd->add_option("--distance", a->distance, "Plane's z from the front reference plane")
      ->capture_default_str();
  cmd->add_option("--size", a->size, "Plane's width x height, or one length for a square")
      ->capture_default_str();
  cmd->add_option("--res", a->res, "Pixels, e.g. 256x256")->capture_default_str();
  cmd->add_option("--centre", a->centre, "Plane centre XxY")->capture_default_str();
  cmd->add_option("--method", a->method, "Reconstruction: exact (Eq. 8) or approx (Eq. 16)")
      ->capture_default_str();
  cmd->add_option("--quadrature", a->quadrature, "approx: Gauss nodes per half grid step")
      ->capture_default_str();
  cmd->add_option("--supersample", a->supersample, "approx: samples per pixel axis")
      ->capture_default_str();
  cmd->add_option("--exposure", a->exposure, "PNG: exposure in stops")->capture_default_str();
  cmd->add_option("--storage", a->storage, "Hold the data as float32, half, rgbe or auto (half)")
      ->capture_default_str();
  cmd->add_flag("--no-clamp", a->noClamp,
                "Keep negative irradiance (from negative coefficients): alone, the same as "
                "--reconstruction signed");
  cmd->add_option("--reconstruction", a->reconstruction,
                  std::string(kReconstructionHelp) + " (default: nonnegative)");
  cmd->add_option("--out", a->out, "Output image: .exr, .pfm (linear W/m^2) or .png (tone-mapped)")
      ->required();
  cmd->add_option("--preview", a->preview, "Also write the tone-mapped PNG here");
  cmd->add_option("--counts", a->counts, "Ray file: also write the rays per pixel (.exr)");
  cmd->callback([a] { runProject(*a); });
}

void addSynthCommand(CLI::App& app) {
  auto a = std::make_shared<SynthArgs>();
  CLI::App* cmd =
      app.add_subcommand("synth", "Write a synthetic light field whose true radiance is known");
  cmd->add_option("--views", a->views, "View grid")->capture_default_str();
  cmd->add_option("--spacing", a->spacing, "Filter spacing on S")->capture_default_str();
  cmd->add_option("--window", a->window,
                  "Pixels per view (60x60), or the window's size on M (15mmx15mm: a whole number "
                  "of --pitch)")
      ->capture_default_str();
  cmd->add_option("--pitch", a->pitch, "Pixel pitch on M")->capture_default_str();
  cmd->add_option("--gap", a->gap, "zS: front reference plane to S")->capture_default_str();
  cmd->add_option("--sensor-distance", a->distance, "d: S to M")->capture_default_str();
  cmd->add_option("--aperture", a->aperture, "Beam aperture radius on S")->capture_default_str();
  cmd->add_option("--spread", a->spread, "Beam angular spread (radians, Gaussian sigma)")
      ->capture_default_str();
  cmd->add_option("--tilt", a->tilt, "Beam tilt XxY (radians)")->capture_default_str();
  cmd->add_option("--basis", a->basis, "Reconstruction basis")->capture_default_str();
  cmd->add_option("--storage", a->storage, "float32, half, rgbe or auto (half)")
      ->capture_default_str();
  cmd->add_flag("--fixed-window", a->fixedWindow,
                "The sensor does not move with the filter (shift 0)");
  cmd->add_option("--out", a->out, "Light field file (.exr)")->required();
  cmd->callback([a] { runSynth(*a); });
}

}  // namespace

void addLightFieldCommands(CLI::App& app) {
  addInfoCommand(app);
  addProjectCommand(app);
  addSynthCommand(app);
}

}  // namespace luxfield::cli
