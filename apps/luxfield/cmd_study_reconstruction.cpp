// luxfield study reconstruction: the signed, clamped and non-negative readings of measured light
// fields against their luminaires' truth, on planes at 1 to 100 lamp sizes, as projections and as
// the photons a renderer gets (docs/RESULTS.md, docs/METHOD.md section 3.1).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/image/io.h"
#include "luxfield/image/metrics.h"
#include "luxfield/image/tonemap.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/nonnegative.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/sampling/splat.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {

namespace {

// One plane's pictures (tone-mapped on the truth's scale) and EXRs into the pictures folder.
void writeStudyPictures(const std::filesystem::path& dir, const std::string& base,
                        const Image& truth, const Image& signedImage, const Image& nonnegImage,
                        const Image& photons, const Image& clampedPhotons) {
  const double scale = toneMapScale(truth);
  writeToneMapped(dir / (base + "_truth.png"), truth, scale);
  writeToneMapped(dir / (base + "_signed.png"), signedImage, scale);
  writeToneMapped(dir / (base + "_nonnegative.png"), nonnegImage, scale);
  writeToneMapped(dir / (base + "_photons.png"), photons, scale);
  writeToneMapped(dir / (base + "_photons_clamped.png"), clampedPhotons, scale);
  writeExr(dir / (base + "_truth.exr"), truth);
  writeExr(dir / (base + "_photons.exr"), photons);
  writeExr(dir / (base + "_nonnegative.exr"), nonnegImage);
}

// The non-negative field of a measurement, and what making it did, into the study.
LightField nonNegativeFor(const LightField& measured, ReconstructionStudy& r) {
  NonNegativeStats stats;
  LightField nonneg = makeNonNegative(measured, &stats);
  r.negativeShare = stats.coefficients ? static_cast<double>(stats.negativeCoefficients) /
                                             static_cast<double>(stats.coefficients)
                                       : 0;
  r.mostNegative = stats.mostNegative;
  r.movedFlux = stats.movedFlux;
  r.seconds = stats.seconds;
  r.steps = stats.farthest;
  return nonneg;
}

}  // namespace

ReconstructionStudy studyReconstruction(const std::string& name, const Luminaire& lum,
                                        const LightField& measured,
                                        const std::vector<EvaluationPlane>& planes,
                                        const ReconstructionOptions& o) {
  ReconstructionStudy r;
  r.name = name;
  const LightField nonneg = nonNegativeFor(measured, r);
  const EmissionSampler clampedSampler(measured), sampler(nonneg);
  r.eq10 = measured.totalFlux().luminance();
  r.nonnegativeFlux = nonneg.totalFlux().luminance();
  bool fluxDone = false;
  for (const EvaluationPlane& e : planes) {
    ReconstructionRow row;
    row.plane = e.name;
    row.distance = e.plane.distance;
    GroundTruthSpec gt;
    gt.plane = e.plane;
    gt.targetRelativeRmse = o.truthAccuracy;
    gt.maxPhotons = int64_t{1} << 28;
    gt.seed = o.seed + 17;
    const GroundTruthResult truth = projectLuminaire(lum, gt);
    row.truthError = truth.relativeRmse;
    ProjectionSpec signedPlane = e.plane;
    signedPlane.clamp = false;
    const Image signedUnclamped = project(measured, signedPlane);
    row.signedUnclampedError = relativeRmseY(signedUnclamped, truth.irradiance);
    Image signedImage = signedUnclamped;  // the irradiance clamped at 0, as `project` shows it
    for (float& v : signedImage.data()) v = std::max(v, 0.0f);
    const Image nonnegImage = project(nonneg, e.plane);
    const PhotonProjection photons = splatPhotons(sampler, e.plane, o.photons, o.seed);
    const PhotonProjection clampedPhotons =
        splatPhotons(clampedSampler, e.plane, o.photons, o.seed);
    row.signedError = relativeRmseY(signedImage, truth.irradiance);
    row.nonnegativeError = relativeRmseY(nonnegImage, truth.irradiance);
    row.photonsError = relativeRmseY(photons.irradiance, truth.irradiance);
    row.clampedPhotonsError = relativeRmseY(clampedPhotons.irradiance, truth.irradiance);
    row.photonsAgainstProjection = relativeRmseY(photons.irradiance, nonnegImage);
    row.photonNoise = photons.relativeNoise;
    row.clampedPhotonNoise = clampedPhotons.relativeNoise;
    if (!fluxDone) {
      r.photonFlux = photons.flux.luminance();
      r.clampedPhotonFlux = clampedPhotons.flux.luminance();
      fluxDone = true;
    }
    if (!o.pictures.empty())
      writeStudyPictures(o.pictures, fmt::format("{}_{}", name, e.name), truth.irradiance,
                         signedImage, nonnegImage, photons.irradiance, clampedPhotons.irradiance);
    if (!quiet())
      std::printf(
          "  %-24s %-6s z = %-9s (%s wide) signed %.4f (unclamped %.4f) nonnegative %.4f  photons "
          "%.4f (clamped %.4f; noise %.4f)\n",
          name.c_str(), e.name.c_str(), formatLength(e.plane.distance).c_str(),
          formatLength(e.plane.width).c_str(), row.signedError, row.signedUnclampedError,
          row.nonnegativeError, row.photonsError, row.clampedPhotonsError, row.photonNoise);
    r.rows.push_back(row);
  }
  return r;
}

nlohmann::json toJson(const ReconstructionStudy& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ReconstructionRow& x : r.rows)
    rows.push_back({{"plane", x.plane},
                    {"distance", x.distance},
                    {"truthError", x.truthError},
                    {"signed", x.signedError},
                    {"signedUnclamped", x.signedUnclampedError},
                    {"nonnegative", x.nonnegativeError},
                    {"photons", x.photonsError},
                    {"clampedPhotons", x.clampedPhotonsError},
                    {"photonsAgainstProjection", x.photonsAgainstProjection},
                    {"photonNoise", x.photonNoise},
                    {"clampedPhotonNoise", x.clampedPhotonNoise}});
  return {{"name", r.name},
          {"negativeShare", r.negativeShare},
          {"mostNegative", r.mostNegative},
          {"movedFlux", r.movedFlux},
          {"seconds", r.seconds},
          {"steps", r.steps},
          {"eq10Flux", r.eq10},
          {"nonnegativeFlux", r.nonnegativeFlux},
          {"photonFlux", r.photonFlux},
          {"clampedPhotonFlux", r.clampedPhotonFlux},
          {"planes", rows}};
}

std::string reconstructionTable(const std::vector<ReconstructionStudy>& studies) {
  std::string md =
      "| measurement | negative coefficients | plane | z | signed projection | non-negative "
      "projection | photons "
      "(non-negative) | photons (clamped, the paper) | photon noise | photon flux / Eq. 10 |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const ReconstructionStudy& r : studies)
    for (const ReconstructionRow& x : r.rows)
      md += fmt::format(
          "| {} | {:.1f} % (down to {:.0f} %) | {} | {} | {:.2f} % | {:.2f} % | {:.2f} % | {:.2f} "
          "% | {:.2f} % | {:.4f} |\n",
          r.name, 100 * r.negativeShare, 100 * r.mostNegative, x.plane, formatLength(x.distance),
          100 * x.signedError, 100 * x.nonnegativeError, 100 * x.photonsError,
          100 * x.clampedPhotonsError, 100 * x.photonNoise, r.eq10 > 0 ? r.photonFlux / r.eq10 : 0);
  return md;
}

namespace {

struct Args {
  std::string out, luminaires = "slide-projector,maglite,led-flashlight,bike-light", setups = "A,B",
                   sizes = "1,2,5,20,100";
  std::string lightfield, luminaire, distances, widths;
  int views = 9, resolution = 64;
  double truthAccuracy = 0.01, samplingAccuracy = 0.05;
  int64_t photons = 4000000;
  uint64_t seed = 1;
  bool pictures = false, save = false;
};

// Planes at k lamp sizes beyond S (the size: the larger side of the luminaire's exit region), or
// at the given distances, each sized to the beam there.
std::vector<EvaluationPlane> planesFor(const Luminaire& lum, const Args& a,
                                       const StudyLuminaire& study, double gap) {
  std::vector<EvaluationPlane> planes;
  if (!a.widths.empty() && a.distances.empty()) fail("--widths: goes with --distances");
  if (!a.distances.empty()) {
    const std::vector<std::string> d = splitList(a.distances, "--distances");
    const std::vector<std::string> w =
        a.widths.empty() ? std::vector<std::string>{} : splitList(a.widths, "--widths");
    if (!w.empty() && w.size() != d.size())
      fail("--widths: {} widths for {} distances", w.size(), d.size());
    for (size_t i = 0; i < d.size(); ++i) {
      const double z = parsePositiveLength(d[i], "--distances");
      std::string name = formatLength(z);
      std::erase(name, ' ');
      EvaluationPlane e = evaluationPlane(lum, name, z, a.resolution, study.beam, gap);
      if (!w.empty()) {
        e.plane.width = e.plane.height = parsePositiveLength(w[i], "--widths");
        e.plane.resX = e.plane.resY = a.resolution;
        e.plane.centre = {0, 0};
      }
      planes.push_back(e);
    }
    return planes;
  }
  const ExitRegion e = lum.exitRegion();
  const double size = std::max(e.xMax - e.xMin, e.yMax - e.yMin);
  for (const std::string& k : splitList(a.sizes, "--sizes")) {
    const double f = parseNumber(k, "--sizes");
    if (!(f > 0) || f > 1e4) fail("--sizes: '{}' is not a number of lamp sizes in (0, 10000]", k);
    planes.push_back(
        evaluationPlane(lum, fmt::format("{}x", k), gap + f * size, a.resolution, study.beam, gap));
  }
  return planes;
}

void run(const Args& a) {
  if (a.out.empty()) fail("study reconstruction: --out DIR is required");
  if (a.photons < 1000 || a.photons > (int64_t{1} << 32))
    fail("--photons: {} is outside [1000, 2^32]", a.photons);
  if (a.resolution < 8 || a.resolution > 1024)
    fail("--resolution: {} is outside [8, 1024]", a.resolution);
  if (!(a.truthAccuracy > 0) || a.truthAccuracy > 1)
    fail("--truth-accuracy: a relative RMSE in (0, 1], got {}", a.truthAccuracy);
  ReconstructionOptions ro;
  ro.photons = static_cast<uint64_t>(a.photons);
  ro.seed = a.seed;
  ro.truthAccuracy = a.truthAccuracy;
  const OutputFolder folder(a.out);  // none left behind, empty, by an interrupted run
  if (a.pictures) ro.pictures = a.out;
  std::vector<ReconstructionStudy> studies;
  auto save = [&] {
    nlohmann::json all = nlohmann::json::array();
    for (const ReconstructionStudy& s : studies) all.push_back(toJson(s));
    OutputBatch batch;
    writeTextFileAtomic(batch.stage(std::filesystem::path(a.out) / "reconstruction.json"),
                        all.dump(2) + "\n");
    writeTextFileAtomic(batch.stage(std::filesystem::path(a.out) / "reconstruction.md"),
                        reconstructionTable(studies));
    batch.commitAll();
  };
  ConvergenceOptions o;
  o.resolution = a.resolution;
  o.samplingAccuracy = a.samplingAccuracy;
  o.seed = a.seed;
  if (!a.lightfield.empty()) {
    if (a.luminaire.empty())
      fail("study reconstruction: --lightfield needs --luminaire (the model it measures)");
    const LightField lf = readLightField(a.lightfield);
    const auto lum = makeLuminaire(a.luminaire);
    o.gap = lf.geometry().zS;
    const StudyLuminaire study = studyLuminaire(*lum, o);
    studies.push_back(studyReconstruction(std::filesystem::path(a.lightfield).filename().string(),
                                          *lum, lf, planesFor(*lum, a, study, o.gap), ro));
    save();
  } else {
    if (!a.luminaire.empty())
      fail("study reconstruction: --luminaire goes with --lightfield; use --luminaires");
    for (const std::string& name : splitList(a.luminaires, "--luminaires")) {
      const auto lum = makeLuminaire(name);
      const StudyLuminaire study = studyLuminaire(*lum, o);
      for (const std::string& setup : splitList(a.setups, "--setups")) {
        if (setup != "A" && setup != "B") fail("--setups: A or B, got '{}'", setup);
        SimulationSpec spec = studySpec(study, setup, "dual", a.views, o);
        const LightField lf = simulate(*lum, spec);
        if (a.save)
          writeLightField(std::filesystem::path(a.out) / fmt::format("{}_{}.lf.exr", name, setup),
                          lf);
        studies.push_back(studyReconstruction(fmt::format("{}_{}", name, setup), *lum, lf,
                                              planesFor(*lum, a, study, o.gap), ro));
        save();
      }
    }
  }
  if (!quiet()) std::printf("wrote %s/reconstruction.{json,md}\n", a.out.c_str());
}

}  // namespace

void addReconstructionStudy(CLI::App* study) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = study->add_subcommand("reconstruction",
                                        "Signed, clamped and non-negative readings of measured "
                                        "light fields against the truth (docs/RESULTS.md)");
  cmd->add_option("--out", a->out, "Output folder (reconstruction.json, reconstruction.md)");
  cmd->add_option("--luminaires", a->luminaires,
                  "Comma-separated virtual luminaires, each measured in every setup")
      ->capture_default_str();
  cmd->add_option("--setups", a->setups, "A,B")->capture_default_str();
  cmd->add_option("--views", a->views, "Views per axis of the measurements")->capture_default_str();
  cmd->add_option("--lightfield", a->lightfield,
                  "Study this light field file instead (with --luminaire, the model it measures)");
  cmd->add_option("--luminaire", a->luminaire, "--lightfield: the luminaire model it measures");
  cmd->add_option("--sizes", a->sizes, "Planes at these many lamp sizes beyond S")
      ->capture_default_str();
  cmd->add_option("--distances", a->distances,
                  "Planes at these distances from the front plane instead, e.g. 250mm,750mm");
  cmd->add_option("--widths", a->widths,
                  "--distances: square planes of these widths centred on the axis (default: sized "
                  "to the beam)");
  cmd->add_option("--resolution", a->resolution, "Pixels across each plane")->capture_default_str();
  cmd->add_option("--photons", a->photons, "Photons binned per reading and plane")
      ->capture_default_str();
  cmd->add_option("--truth-accuracy", a->truthAccuracy, "Ground truth accuracy")
      ->capture_default_str();
  cmd->add_option("--sampling-accuracy", a->samplingAccuracy,
                  "Simulation: photon accuracy per view pixel")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->add_flag("--save", a->save,
                "Also write each simulated measurement (NAME_SETUP.lf.exr) into the output folder");
  cmd->add_flag("--pictures", a->pictures,
                "Also write truth, projections and photons per plane (PNG, EXR)");
  cmd->callback([a] { run(*a); });
}

}  // namespace luxfield::cli
