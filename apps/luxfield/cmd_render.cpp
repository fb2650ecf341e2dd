// luxfield render SCENE.json --integrator path --spp N --out img.exr [--seed S]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include "commands.h"
#include "luxfield/image/io.h"
#include "luxfield/image/metrics.h"
#include "luxfield/image/tonemap.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/render/pathtracer.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/render/render_job.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {
namespace {

struct RenderArgs {
  std::string scene, out, integrator = "path", exposure = "auto", res, tone = "filmic";
  int spp = 64, maxDepth = 32, seeds = 1;
  bool farField = false;
  uint64_t seed = 1;
  // Photon mapping.
  int64_t photons = 200000, globalPhotons = -1, causticPhotons = -1;
  std::string direct = "sample", radius = "0.25m", kernel = "epanechnikov", directRadius,
              photonNumbers = "quasi-random";
  int k = 64, gather = 64, lightSamples = 1;
  double normalCos = -1, irradianceGlobalShare = 0.5;
  int64_t irradiancePoints = 500000;
  bool noFinalGather = false, plainDistance = false, twoSided = false, noEdgeCorrection = false;
};

// The PNG (docs/SCENE.md, tonemap.h): --tone filmic (exposure from the lit pixels, a filmic
// shoulder) or clip (the 99.5th percentile to 1); --exposure in stops replaces the automatic one.
void writePreview(const fs::path& png, const Image& img, const std::string& exposure,
                  ToneCurve tone) {
  writeRenderPreview(png, img, tone,
                     exposure == "auto" ? std::nan("") : parseNumber(exposure, "--exposure"));
}

// The scene and every file it names (light fields, their tables, meshes, textures, IES and ray
// files) are inputs: neither the image nor its PNG may replace one.
void checkRenderOutputs(const RenderArgs& a) {
  const std::string ext = lowerExtension(a.out);
  if (ext != ".exr" && ext != ".pfm")
    fail("--out: {} must be .exr or .pfm (a tone-mapped .png is written beside it)", a.out);
  checkOutputFile(a.out);
  std::vector<fs::path> inputs{a.scene};
  std::error_code ec;
  const fs::path base = fs::path(a.scene).parent_path();
  std::function<void(const nlohmann::json&)> collect = [&](const nlohmann::json& j) {
    if (j.is_string()) {
      const fs::path f = fs::path(j.get<std::string>()).is_absolute()
                             ? fs::path(j.get<std::string>())
                             : base / j.get<std::string>();
      if (fs::is_regular_file(f, ec)) {
        inputs.push_back(f);
        inputs.push_back(defaultTablePath(f));
      }
    } else if (j.is_object() || j.is_array()) {
      for (const auto& x : j) collect(x);
    }
  };
  if (fs::is_regular_file(a.scene, ec)) collect(parseJsonText(readTextFile(a.scene), a.scene));
  checkNotAnInput(a.out, inputs);
  checkNotAnInput(fs::path(a.out).replace_extension(".png"), inputs, "--out (its PNG)");
}

PhotonRenderOptions photonOptions(const RenderArgs& a) {
  PhotonRenderOptions po;
  po.photons.direct = a.photons;
  po.photons.global = a.globalPhotons >= 0 ? a.globalPhotons : a.photons;
  po.photons.caustic = a.causticPhotons >= 0 ? a.causticPhotons : a.photons / 4;
  po.direct = parseDirectMode(a.direct);
  po.density.k = a.k;
  po.density.kernel = parseDensityKernel(a.kernel);
  po.density.maxRadius = parsePositiveLength(a.radius, "--radius");
  if (!a.directRadius.empty())
    po.directRadius = parsePositiveLength(a.directRadius, "--direct-radius");
  po.density.tangentPlane = !a.plainDistance;
  po.density.minNormalCos = a.normalCos;
  po.density.oneSided = !a.twoSided;
  po.spp = a.spp;
  po.gatherRays = a.gather;
  po.lightSamples = a.lightSamples;
  po.finalGather = !a.noFinalGather;
  po.edgeCorrection = !a.noEdgeCorrection;
  po.photonNumbers = parsePhotonNumbers(a.photonNumbers);
  if (po.photonNumbers == PhotonNumbers::QuasiRandom && po.density.kernel == DensityKernel::Box &&
      !quiet())
    std::fprintf(stderr,
                 "luxfield: note: the box kernel reads quasi-random photons about 1/(2k) low (%.1f "
                 "%% at --k %d); "
                 "--kernel epanechnikov reads them without bias (docs/PHOTONS.md)\n",
                 50.0 / po.density.k, po.density.k);
  po.irradiancePoints = static_cast<size_t>(a.irradiancePoints);
  po.irradianceGlobalShare = a.irradianceGlobalShare;
  po.maxDepth = a.maxDepth;
  return po;
}

void printRenderSummary(const RenderArgs& a, const Scene& scene, const Image& img,
                        const fs::path& png, const RenderJobReport& r) {
  if (!quiet())
    std::printf(
        "wrote %s and %s: %dx%d, %d samples per pixel, %zu primitives, %zu lights, %.2f s (%.3g M "
        "samples/s)\n",
        a.out.c_str(), png.string().c_str(), img.width(), img.height(), a.spp,
        scene.primitiveCount(), scene.lights.size(), r.seconds,
        static_cast<double>(img.width()) * img.height() * a.spp / r.seconds / 1e6);
  if (!quiet() && a.farField)
    std::printf(
        "  far field: %d measured light%s replaced by %s own far field (a point light at the "
        "photometric centre)\n",
        scene.farFieldLights, scene.farFieldLights == 1 ? "" : "s",
        scene.farFieldLights == 1 ? "its" : "their");
  // The noise figures go out even with --quiet: they are the result of --seeds.
  if (a.seeds > 1)
    std::printf(
        "  noise (%d seeds, the two halves' relative difference over %d lit regions of 16 x 9): "
        "median %.2f %%, "
        "worst %.2f %% (region row %d, column %d)\n",
        a.seeds, r.noise.regions, 100 * r.noise.median, 100 * r.noise.worst, r.noise.worstRow,
        r.noise.worstColumn);
  const PhotonRenderStats& stats = r.photons;
  if (!quiet() && a.integrator == "photonmap")
    std::printf(
        "  importance tables %.3f s, particle emission %.3f s (%lld emitted, %zu stored, %.3g "
        "M/s), "
        "irradiance precomputation %.3f s, rendering %.3f s\n",
        stats.tableSeconds, stats.emitSeconds, static_cast<long long>(stats.emitted), stats.stored,
        stats.emitSeconds > 0 ? static_cast<double>(stats.emitted) / stats.emitSeconds / 1e6 : 0.0,
        stats.precomputeSeconds, stats.renderSeconds);
  // A NaN or infinite sample is a bug (a pdf of 0, a division by a zero cosine): never silent.
  if (r.nonFinite > 0)
    std::fprintf(stderr,
                 "luxfield: warning: %lld camera samples were NaN or infinite and were dropped\n",
                 static_cast<long long>(r.nonFinite));
  else if (!quiet())
    std::printf("  non-finite samples: 0\n");
}

void runRender(const RenderArgs& a) {
  checkRenderOutputs(a);
  RenderJob job;
  job.integrator = parseRenderIntegrator(a.integrator);
  if (a.exposure != "auto") (void)parseNumber(a.exposure, "--exposure");
  const ToneCurve tone = parseToneCurve(a.tone);
  job.path.spp = a.spp;
  job.path.maxDepth = a.maxDepth;
  if (job.integrator == RenderIntegrator::PhotonMap) {
    if (a.photons < 1) fail("--photons: at least 1");
    job.photonMap = photonOptions(a);
    checkPhotonMemory(job.photonMap.photons);  // before the scene's tables are built
  }
  job.seeds = a.seeds;
  job.seed = a.seed;
  SceneOptions sceneOptions;
  sceneOptions.farField = a.farField;
  auto scene = loadScene(a.scene, sceneOptions);
  if (a.farField && scene->farFieldLights == 0)
    fail("--far-field: {} has no measured light (lightfield or tm25) to replace by its far field",
         a.scene);
  if (!a.res.empty())
    std::tie(scene->camera.resX, scene->camera.resY) = parseCountPair(a.res, "--res");
  RenderJobReport report;
  const Image img = render(*scene, job, &report);
  const fs::path png = fs::path(a.out).replace_extension(".png");
  OutputBatch batch;
  writeImage(batch.stage(a.out), img);
  writePreview(batch.stage(png), img, a.exposure, tone);
  batch.commitAll();
  printRenderSummary(a, *scene, img, png, report);
}

}  // namespace

// The photon mapper's options (--integrator photonmap).
void addPhotonMapOptions(CLI::App* cmd, RenderArgs* a) {
  cmd->add_option("--photons", a->photons,
                  "photonmap: photons emitted for the direct map (and, by default, the global map)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{0}, static_cast<int64_t>(kMaxStoredPhotons)));
  cmd->add_option("--global-photons", a->globalPhotons,
                  "photonmap: photons for the global map (default: --photons)")
      ->check(CLI::Range(int64_t{0}, static_cast<int64_t>(kMaxStoredPhotons)));
  cmd->add_option("--caustic-photons", a->causticPhotons,
                  "photonmap: photons for the caustic map (default: --photons / 4)")
      ->check(CLI::Range(int64_t{0}, static_cast<int64_t>(kMaxStoredPhotons)));
  cmd->add_option(
         "--direct", a->direct,
         "photonmap: direct light from the map, by light sampling, or guided by the direct map")
      ->capture_default_str();
  cmd->add_option("--k", a->k, "photonmap: photons per density estimate")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 16));
  cmd->add_option("--kernel", a->kernel,
                  "photonmap: density estimate's kernel over the disc: epanechnikov (reads "
                  "quasi-random photons without bias), box (the paper's) or cone")
      ->capture_default_str();
  cmd->add_option("--radius", a->radius, "photonmap: largest search radius")->capture_default_str();
  cmd->add_option("--direct-radius", a->directRadius,
                  "photonmap: largest search radius of the direct and caustic maps' estimates "
                  "(default: --radius)");
}

// Final gathering, the irradiance points and the density estimate's finer options.
void addGatherOptions(CLI::App* cmd, RenderArgs* a) {
  cmd->add_option("--gather", a->gather, "photonmap: final-gathering rays per camera sample")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 16));
  cmd->add_option("--light-samples", a->lightSamples, "photonmap: light samples per camera sample")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 16));
  cmd->add_flag("--no-final-gather", a->noFinalGather,
                "photonmap: read the global map at the first diffuse hit");
  cmd->add_flag("--no-edge-correction", a->noEdgeCorrection,
                "photonmap: divide the direct and caustic maps' estimates by the whole disc, also "
                "where the surface ends within it");
  cmd->add_option("--photon-numbers", a->photonNumbers,
                  "photonmap: each emitted photon's first numbers (the light's pick, its origin "
                  "and direction): quasi-random (an "
                  "Owen-scrambled Sobol sequence: the photons cover the lights' rays evenly, far "
                  "less noise; read them with a tapered "
                  "--kernel) or random (the paper's)")
      ->capture_default_str();
  cmd->add_option("--irradiance-points", a->irradiancePoints,
                  "photonmap: final gathering's precomputed irradiance at about this many photons, "
                  "chosen at random (0: a quarter of them)")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 40));
  cmd->add_option("--irradiance-global-share", a->irradianceGlobalShare,
                  "photonmap: the share of those points taken from the global map (the rest from "
                  "the direct and caustic maps)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--normal-cos", a->normalCos,
                  "photonmap: count only photons whose surface normal is within acos(C) "
                  "of the query's (Jensen's test; -1, the default, counts all)")
      ->capture_default_str()
      ->check(CLI::Range(-1.0, 1.0));
  cmd->add_flag("--plain-distance", a->plainDistance,
                "photonmap: 3D distance instead of the tangent-plane distance");
  cmd->add_flag("--two-sided", a->twoSided,
                "photonmap: accept photons from both sides of a surface");
}

void addRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd =
      app.add_subcommand("render", "Render a scene (docs/SCENE.md) with the reference path tracer");
  cmd->add_option("scene", a->scene, "Scene (.json)")->required();
  cmd->add_option("--integrator", a->integrator, "path (the reference) or photonmap")
      ->capture_default_str();
  cmd->add_option("--spp", a->spp, "Samples per pixel (camera rays)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  addPhotonMapOptions(cmd, a.get());
  addGatherOptions(cmd, a.get());
  cmd->add_option("--max-depth", a->maxDepth, "Longest path (bounces)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1 << 16));
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->add_option("--res", a->res, "Override the camera's resolution, e.g. 320x240");
  cmd->add_option("--seeds", a->seeds,
                  "Render with this many seeds (--seed, --seed + 1, ...), write their mean and "
                  "print the noise: "
                  "the relative difference of the halves per lit region (median and worst)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_flag(
      "--far-field", a->farField,
      "Replace every measured light (lightfield, tm25) by a point light with its own far field "
      "(what `luxfield ies` writes for it) at its photometric centre");
  cmd->add_option(
         "--tone", a->tone,
         "PNG: filmic (exposure from the lit pixels, a shoulder that keeps highlights) or clip "
         "(the 99.5th percentile to white, the rest clipped)")
      ->capture_default_str();
  cmd->add_option("--exposure", a->exposure,
                  "PNG: stops, or auto (from the image, by --tone's rule)")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "Image (.exr or .pfm, linear radiance); the PNG goes beside it")
      ->required();
  cmd->callback([a] { runRender(*a); });
}

}  // namespace luxfield::cli
