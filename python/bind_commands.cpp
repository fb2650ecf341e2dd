// luxfield._core: the measurement, the processing of a capture, rendering and projection as
// library calls with typed keywords (the CLI's options under their Python names: dual_width for
// --dual-width). Results come back as objects and arrays; `out` also writes them where given.
// What has no keyword here (the camera simulator, the error budget, --resume) is the CLI's:
// luxfield.command().
#include <set>

#include "commands.h"
#include "convert.h"
#include "luxfield/acquire/rays.h"
#include "luxfield/acquire/setup.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/nonnegative.h"
#include "luxfield/photometry/eulumdat.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/process/capture.h"
#include "luxfield/process/check.h"
#include "luxfield/render/render_job.h"
#include "luxfield/util/fileio.h"

using namespace pybind11::literals;

namespace luxfield::python {
namespace {

// The keywords a call was given, taken one by one with their type: what is left at the end is
// not a keyword of the call, an error naming it and the call's keywords.
class Keywords {
 public:
  Keywords(const char* call, const py::kwargs& kwargs) : call_(call), kwargs_(kwargs) {}

  bool has(const char* key) {
    known_.insert(key);
    return kwargs_.contains(key) && !kwargs_[key].is_none();
  }
  py::object get(const char* key) { return kwargs_[key]; }

  std::string text(const char* key, const std::string& fallback) {
    if (!has(key)) return fallback;
    const py::object v = get(key);
    if (!py::isinstance<py::str>(v)) typeError(v, key, "a string");
    return v.cast<std::string>();
  }
  bool flag(const char* key, bool fallback) {
    if (!has(key)) return fallback;
    const py::object v = get(key);
    if (!py::isinstance<py::bool_>(v)) typeError(v, key, "True or False");
    return v.cast<bool>();
  }
  double number(const char* key, double fallback) {
    if (!has(key)) return fallback;
    const double x = real(get(key), key);
    if (!std::isfinite(x)) fail("{}: must be finite, got {}", key, x);
    return x;
  }
  long long whole(const char* key, long long fallback, long long lo, long long hi) {
    return has(key) ? integer64(get(key), key, lo, hi) : fallback;
  }
  double metres(const char* key, double fallback) {
    return has(key) ? length(get(key), key) : fallback;
  }
  std::pair<double, double> lengths(const char* key, std::pair<double, double> fallback) {
    return has(key) ? size2(get(key), key) : fallback;
  }
  // A count pair: (9, 9), "9x9" or one count for both.
  std::pair<int, int> counts(const char* key, std::pair<int, int> fallback, int hi) {
    if (!has(key)) return fallback;
    const py::object v = get(key);
    if (py::isinstance<py::str>(v))
      return named(key, [&] { return parseCountPair(v.cast<std::string>(), key); });
    if (py::isinstance<py::sequence>(v)) {
      const auto seq = v.cast<py::sequence>();
      if (seq.size() != 2) fail("{}: give one count or two", key);
      return {integer(seq[0], key, 1, hi), integer(seq[1], key, 1, hi)};
    }
    const int n = integer(v, key, 1, hi);
    return {n, n};
  }
  // Keywords given that the call does not know.
  void finish(const char* elsewhere) const {
    std::vector<std::string> unknown;
    for (const auto& [k, v] : kwargs_)
      if (!known_.count(py::str(k).cast<std::string>()))
        unknown.push_back(py::str(k).cast<std::string>());
    if (unknown.empty()) return;
    std::string all;
    for (const std::string& k : known_) all += (all.empty() ? "" : ", ") + k;
    fail("{}: unknown keyword {} (its keywords: {}){}", call_, unknown.front(), all, elsewhere);
  }

 private:
  const char* call_;
  const py::kwargs& kwargs_;
  std::set<std::string> known_;
};

// A library error's parameter ("max samples per pixel") as its keyword ("max_samples"): the CLI's
// flag for it (cli::flagOf, the one table of names spelled otherwise) with '_' for '-'.
template <typename F>
auto keywordErrors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ParameterError& e) {
    std::string key = cli::flagOf(e.parameter()).substr(2);
    std::replace(key.begin(), key.end(), '-', '_');
    throw ParameterError(key, e.problem());
  }
}

// The field the returned LightField reads, as LightField.open's reconstruction (the file written
// to out holds the measurement itself).
FieldReconstruction reconstructionOf(Keywords& k) {
  return named("reconstruction",
               [&] { return parseFieldReconstruction(k.text("reconstruction", "nonnegative")); });
}

std::shared_ptr<const Luminaire> luminaireOf(Keywords& k) {
  if (!k.has("luminaire"))
    fail("luminaire: required (a name: luxfield.luminaire_names(), or a luxfield.Luminaire)");
  const py::object v = k.get("luminaire");
  if (py::isinstance<PyLuminaire>(v)) return v.cast<const PyLuminaire&>().lum;
  const std::string name = k.text("luminaire", "");
  nlohmann::json params = nlohmann::json::object();
  if (k.has("params")) {
    const py::object p = k.get("params");
    if (!py::isinstance<py::dict>(p))
      typeError(p, "params", "a dict of the luminaire's parameters");
    for (const auto& [key, value] : p.cast<py::dict>()) {
      std::string s = py::str(key).cast<std::string>();
      std::replace(s.begin(), s.end(), '_', '-');
      params[s] = toJson(value);
    }
  }
  return named("luminaire",
               [&] { return std::shared_ptr<const Luminaire>(makeLuminaire(name, params)); });
}

// simulate's keywords: the geometry (acquire/setup.h) with each setup's defaults, then the
// simulator's settings (SimulationSpec's defaults).
SimulationSpec simulationOf(Keywords& k) {
  const std::string setup = k.text("setup", "A");
  if (setup != "A" && setup != "B") fail("setup: A or B, got '{}'", setup);
  SetupRequest r = defaultSetupRequest(setup == "B" ? Setup::B : Setup::A);
  const bool b = r.setup == Setup::B;
  r.basis = k.text("basis", r.basis);
  std::tie(r.viewsU, r.viewsV) = k.counts("views", {r.viewsU, r.viewsV}, kMaxImageSide);
  if (k.has("spacing")) {
    r.spacing = k.metres("spacing", 0);
    r.dualWidth.reset();
  }
  if (k.has("dual_width")) r.dualWidth = k.metres("dual_width", 0);
  r.gap = k.metres("gap", r.gap);
  r.distance = k.metres(b ? "screen_distance" : "sensor_distance", r.distance);
  std::tie(r.windowWidth, r.windowHeight) =
      k.lengths(b ? "screen" : "sensor", {r.windowWidth, r.windowHeight});
  std::tie(r.resX, r.resY) =
      k.counts(b ? "screen_res" : "sensor_res", {r.resX, r.resY}, kMaxImageSide);
  r.snapPitch = k.flag("snap_pitch", false);
  SimulationSpec spec = keywordErrors([&] { return setupSimulation(r); });
  spec.prefilter = named("prefilter", [&] { return parsePrefilter(k.text("prefilter", "dual")); });
  spec.idealFilter = k.flag("ideal_filter", spec.idealFilter);
  spec.printDpi = k.number("print_dpi", spec.printDpi);
  spec.accuracy = k.number("accuracy", spec.accuracy);
  spec.integrator =
      named("integrator", [&] { return parseIntegrator(k.text("integrator", "auto")); });
  spec.maxSamplesPerPixel =
      static_cast<int>(k.whole("max_samples", spec.maxSamplesPerPixel, 1, 1 << 24));
  spec.maxPhotons =
      k.whole("max_photons", spec.maxPhotons, 1, static_cast<long long>(kMaxStreamedPhotons));
  spec.seed = static_cast<uint64_t>(
      k.whole("seed", static_cast<long long>(spec.seed), 0, std::numeric_limits<long long>::max()));
  NoiseSpec& n = spec.noise;
  n.enabled = k.flag("noise", n.enabled);
  n.fullWell = k.number("full_well", n.fullWell);
  n.readNoise = k.number("read_noise", n.readNoise);
  n.darkCurrent = k.number("dark_current", n.darkCurrent);
  n.bits = static_cast<int>(k.whole("bits", n.bits, 1, 32));
  n.median5x5 = k.flag("median", n.median5x5);
  if (n.median5x5 && !n.enabled) fail("median: needs noise=True");
  spec.screenAlbedo = k.number("albedo", spec.screenAlbedo);
  spec.cameraDistance = k.metres("camera_distance", spec.cameraDistance);
  (void)k.has(b ? "sensor_distance"
                : "screen_distance");  // the other setup's keywords are known, and unused
  (void)k.has(b ? "sensor" : "screen");
  (void)k.has(b ? "sensor_res" : "screen_res");
  return spec;
}

PyLightField simulateCall(const py::kwargs& kwargs) {
  Keywords k("simulate", kwargs);
  const auto lum = luminaireOf(k);
  const SimulationSpec spec = simulationOf(k);
  const std::string out = k.text("out", "");
  const FieldReconstruction r = reconstructionOf(k);
  k.finish("; the camera simulator and the error budget: luxfield.command('simulate', ...)");
  if (!out.empty()) named("out", [&] { checkLightFieldOutput(out); });
  py::gil_scoped_release release;
  LightField measured = keywordErrors([&] { return simulate(*lum, spec); });
  if (!out.empty()) writeLightField(out, measured);
  return PyLightField{std::make_shared<const LightField>(fieldFor(std::move(measured), r)), out, r};
}

PyLightField processCall(const std::string& capture, const py::kwargs& kwargs) {
  Keywords k("process", kwargs);
  ProcessOptions opt;
  opt.median5x5 = k.flag("median", false);
  if (k.has("response"))
    opt.response = named("response", [&] { return parseResponseMethod(k.text("response", "")); });
  opt.weighting =
      named("weighting", [&] { return parseMergeWeighting(k.text("weighting", "exposure")); });
  opt.supersample = static_cast<int>(k.whole("supersample", 0, 0, 64));
  opt.snapPitch = k.flag("snap_pitch", false);
  if (k.has("resolution")) opt.resolution = k.counts("resolution", {0, 0}, kMaxImageSide);
  const bool acceptWarnings = k.flag("accept_warnings", false);
  const std::string out = k.text("out", "");
  const FieldReconstruction r = reconstructionOf(k);
  k.finish("; --resume and --stop-after: luxfield.command('process', ...)");
  if (!out.empty()) {
    named("out", [&] { checkLightFieldOutput(out); });
    named("out", [&] { checkOutsideFolder(out, capture, "out", "the capture folder"); });
  }
  py::gil_scoped_release release;
  // What `luxfield process` refuses before any pixel is read (the checks of `luxfield check`
  // that need none; a warning unless accepted), then the processing, in memory.
  const CaptureCheck check = checkCapture(capture, {.pixels = false});
  if (!check.ok()) fail("{}", check.errors.front().line());
  for (const CheckFinding& w : check.warnings)
    if (!(opt.snapPitch && w.option == "snap pitch") && !acceptWarnings)
      fail("{} (a warning: accept_warnings=True processes the capture anyway)", w.line());
  preflightCapture(*check.spec, opt, check.cameraWidth, check.cameraHeight);
  LightField measured = processCapture(*check.spec, opt);
  if (!out.empty()) writeLightField(out, measured);
  return PyLightField{std::make_shared<const LightField>(fieldFor(std::move(measured), r)), out, r};
}

py::array_t<float> renderCall(const std::string& scenePath, const py::kwargs& kwargs) {
  Keywords k("render", kwargs);
  RenderJob job;
  job.integrator =
      named("integrator", [&] { return parseRenderIntegrator(k.text("integrator", "path")); });
  job.path.spp = static_cast<int>(k.whole("spp", job.path.spp, 1, 1 << 20));
  job.path.maxDepth = static_cast<int>(k.whole("max_depth", job.path.maxDepth, 1, 1024));
  job.seeds = static_cast<int>(k.whole("seeds", 1, 1, 1024));
  job.seed = static_cast<uint64_t>(k.whole("seed", 1, 0, std::numeric_limits<long long>::max()));
  PhotonRenderOptions& po = job.photonMap;
  const long long photons =
      k.whole("photons", 200000, 1, static_cast<long long>(kMaxStoredPhotons));
  po.photons.direct = photons;
  po.photons.global =
      k.whole("global_photons", photons, 0, static_cast<long long>(kMaxStoredPhotons));
  po.photons.caustic =
      k.whole("caustic_photons", photons / 4, 0, static_cast<long long>(kMaxStoredPhotons));
  po.spp = job.path.spp;
  po.maxDepth = job.path.maxDepth;
  po.density.k = static_cast<int>(k.whole("k", po.density.k, 1, 1 << 16));
  po.density.maxRadius = k.metres("radius", 0.25);
  po.gatherRays = static_cast<int>(k.whole("gather", 64, 1, 1 << 16));
  po.direct = named("direct", [&] { return parseDirectMode(k.text("direct", "sample")); });
  po.density.kernel =
      named("kernel", [&] { return parseDensityKernel(k.text("kernel", "epanechnikov")); });
  po.photonNumbers = named("photon_numbers", [&] {
    return parsePhotonNumbers(k.text("photon_numbers", "quasi-random"));
  });
  SceneOptions sceneOptions;
  sceneOptions.farField = k.flag("far_field", false);
  const bool resGiven = k.has("res");
  const std::pair<int, int> res = k.counts("res", {0, 0}, kMaxImageSide);
  const std::string out = k.text("out", "");
  k.finish("; the other photon-map options: luxfield.command('render', ...)");
  if (!out.empty()) {
    const std::string ext = lowerExtension(out);
    if (ext != ".exr" && ext != ".pfm") fail("out: {} must be .exr or .pfm", out);
    named("out", [&] { checkOutputFile(out); });
    named("out", [&] { checkNotAnInput(out, {scenePath}); });
  }
  Image img;
  {
    py::gil_scoped_release release;
    auto scene = loadScene(scenePath, sceneOptions);
    if (sceneOptions.farField && scene->farFieldLights == 0)
      fail("far_field: {} has no measured light (lightfield or tm25) to replace by its far field",
           scenePath);
    if (resGiven) std::tie(scene->camera.resX, scene->camera.resY) = res;
    img = keywordErrors([&] { return render(*scene, job); });
    if (!out.empty()) writeImage(out, img);
  }
  return imageArray(img);
}

// project: a light field, a ray file or an IES file, recognised by content (as the CLI does).
py::array_t<float> projectCall(const std::string& file, const py::object& distance,
                               const py::object& size, const py::object& res,
                               const std::string& method, const py::object& centre,
                               const std::string& reconstruction) {
  ProjectionSpec p = plane(distance, size, res, centre);
  p.method = named("method", [&] { return parseReconstruction(method); });
  const FieldReconstruction r =
      named("reconstruction", [&] { return parseFieldReconstruction(reconstruction); });
  Image img;
  py::gil_scoped_release release;
  switch (inputKind(file)) {
    case InputKind::RayFile:
      img = projectRays(readTm25(file).rayList(), p).irradiance;
      break;
    case InputKind::Ies:
    case InputKind::Eulumdat:
      img = projectIes(readFarField(file), p);
      break;
    default:
      p.clamp = r == FieldReconstruction::Clamped;
      img = project(readLightField(file, StorageKind::Float32, r), p);
  }
  py::gil_scoped_acquire gil;
  return imageArray(img);
}

}  // namespace

void bindCommands(py::module_& mod) {
  mod.def("simulate", &simulateCall,
          "Measures a virtual luminaire as setup A or B would (`luxfield simulate`); keywords are "
          "the command's "
          "options with '_' for '-' (luminaire, setup, views, dual_width, gap, sensor_distance, "
          "sensor, sensor_res, "
          "screen_distance, screen, screen_res, snap_pitch, basis, prefilter, ideal_filter, "
          "print_dpi, accuracy, "
          "integrator, max_samples, max_photons, seed, noise, full_well, read_noise, dark_current, "
          "bits, median, "
          "albedo, camera_distance, params, out). Returns the LightField (also written to out when "
          "given).");
  mod.def(
      "process", &processCall, "capture"_a,
      "A capture folder into a light field (`luxfield process`), in memory: keywords response, "
      "weighting, "
      "median, supersample, snap_pitch, resolution, accept_warnings, out. Returns the LightField.");
  mod.def("render", &renderCall, "scene"_a,
          "Renders a scene (`luxfield render`): keywords integrator, spp, max_depth, seed, seeds, "
          "res, far_field, "
          "photons, global_photons, caustic_photons, k, radius, gather, direct, kernel, "
          "photon_numbers, out. "
          "Returns the linear radiance (H, W, 3), row 0 at the top.");
  mod.def("project", &projectCall, "file"_a, "distance"_a, "size"_a, "res"_a = 256,
          "method"_a = "exact", "centre"_a = py::none(), "reconstruction"_a = "nonnegative",
          "Irradiance (H, W, 3) of a light field, ray file or IES file on the plane z = distance "
          "(`luxfield "
          "project`), row 0 at the top.");
}

}  // namespace luxfield::python
