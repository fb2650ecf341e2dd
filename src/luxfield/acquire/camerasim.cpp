#include "luxfield/acquire/camerasim.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <set>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/rng.h"

namespace luxfield {

namespace {

// The camera's shutter speeds: 1/3 stops, 1/8000 s to 30 s; the nearest one at or below t.
double ladder(double t) {
  const double k = std::floor(3 * std::log2(std::clamp(t, 1.0 / 8000, 30.0)) + 1e-9);
  return std::exp2(k / 3);
}

// One view's window image (rows bottom first) at screen metres (X, Y): the simulated pixels are
// box-filtered irradiance, so the field is taken as constant over each of them (interpolating
// would blur it once more).
bool sampleWindow(const float* view, int W, int H, double ds, double dt, double X, double Y,
                  float out[3]) {
  const double x = X / ds, y = Y / dt;
  if (!(x >= 0 && y >= 0 && x <= W && y <= H)) return false;
  const int k = std::min(static_cast<int>(x), W - 1), j = std::min(static_cast<int>(y), H - 1);
  for (int c = 0; c < 3; ++c) out[c] = view[(static_cast<size_t>(j) * W + k) * 3 + c];
  return true;
}

struct CameraPose {
  Vec3 C, x, y,
      z;  // centre and axes in the screen frame (X along s, Y along t, Z towards the lamp)
  Vec2 project(Vec2 P) const {  // normalised coordinates of a screen point
    const Vec3 d = Vec3(P.x, P.y, 0) - C;
    return {dot(d, x) / dot(d, z), dot(d, y) / dot(d, z)};
  }
};

CameraPose pose(const LightFieldGeometry& g, const CameraSimSpec& cam) {
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  const double c = std::cos(cam.tilt), s = std::sin(cam.tilt);
  CameraPose p;
  p.C = {0.5 * Wm, 0.5 * Hm + cam.cameraHeight * Hm, cam.cameraDistance};
  p.x = {1, 0, 0};
  p.y = {0, -c, s};
  p.z = {0, -s, -c};
  return p;
}

}  // namespace

ScreenMapping simulatedScreenMapping(const LightFieldGeometry& g, const CameraSimSpec& cam,
                                     int width, int height) {
  const CameraPose p = pose(g, cam);
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  const std::vector<Vec2> corners = {{0, 0}, {Wm, 0}, {Wm, Hm}, {0, Hm}};
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (Vec2 P : corners) {
    const Vec2 n = p.project(P);
    x0 = std::min(x0, n.x), x1 = std::max(x1, n.x), y0 = std::min(y0, n.y), y1 = std::max(y1, n.y);
  }
  // The window fills 85 % of the frame (distortion included, roughly); the shift lens puts its
  // centre in the middle of the image.
  Intrinsics K;
  K.k1 = cam.k1;
  K.k2 = cam.k2;
  K.focal = 0.85 * std::min(width / (x1 - x0), height / (y1 - y0));
  const Vec2 centre = p.project({0.5 * Wm, 0.5 * Hm});
  K.cx = 0.5 * width - K.focal * centre.x;
  K.cy = 0.5 * height - K.focal * centre.y;
  std::vector<Vec2> ideal;
  for (Vec2 P : corners) ideal.push_back(K.toIdealPixel(p.project(P)));
  return {K, fitHomography(corners, ideal), 0};
}

namespace {

// The steps of writeSimulatedCapture.

void checkCameraSpec(const CameraSimSpec& cam, const fs::path& dir) {
  if (fs::exists(dir) && !(fs::is_directory(dir) && fs::is_empty(dir)))
    failParameter("capture folder", "{} exists and is not an empty folder (nothing is overwritten)",
                  dir.string());
  if (cam.oversample < 1 || cam.oversample > 16)
    failParameter("capture oversample", "must be in [1, 16]");
  if (cam.exposures < 1 || cam.exposures > 12) failParameter("exposures", "must be in [1, 12]");
  if (!(cam.ratio > 1)) failParameter("exposure ratio", "must be > 1");
  const bool png8 = cam.format == "png8";
  if (!png8 && cam.format != "png16" && cam.format != "tiff16" && cam.format != "exr")
    failParameter("capture format", "png8, png16, tiff16 or exr, got '{}'", cam.format);
  if (png8 && cam.exposures < 2)
    failParameter("exposures", "png8 needs at least 2 (the response is recovered from brackets)");
  if (!(cam.blackLevel >= 0) || cam.blackLevel >= (png8 ? 64 : cam.format == "exr" ? 0.25 : 16384))
    failParameter("black level",
                  "{} is not a black level of {} images (the code of no light, >= 0 and below {})",
                  cam.blackLevel, cam.format,
                  png8                  ? 64
                  : cam.format == "exr" ? 0.25
                                        : 16384);
  if (cam.channels != 1 && cam.channels != 3)
    failParameter("camera channels", "1 (grey) or 3 (RGB), got {}", cam.channels);
  if (!(cam.referenceIrradiance >= 0)) failParameter("reference irradiance", "must be >= 0 W/m^2");
  if (!cam.referenceDir.empty()) {
    const fs::path& r = cam.referenceDir;
    if (fs::exists(r) && !(fs::is_directory(r) && fs::is_empty(r)))
      failParameter("reference folder",
                    "{} exists and is not an empty folder (nothing is overwritten)", r.string());
    if (fs::weakly_canonical(r) == fs::weakly_canonical(dir))
      failParameter("reference folder", "must not be the capture folder");
  }
}

// The sensor's value of no light (a fraction of full scale): the pedestal the black level is.
double blackPedestal(const CameraSimSpec& cam) {
  if (cam.format == "png8")
    return cam.blackLevel > 0 ? inverseSimulatedResponse(cam.blackLevel / 255) : 0.0;
  return cam.format == "exr" ? cam.blackLevel : cam.blackLevel / 65535;
}

// The irradiance through every slide, `f` times finer than the output, without sensor noise
// (the camera adds its own).
MeasuredSlides measureFine(const Luminaire& lum, const SimulationSpec& simIn, int f,
                           LightFieldGeometry& fine) {
  SimulationSpec sim = simIn;
  sim.noise.enabled = false;
  sim.geometry.W *= f;
  sim.geometry.H *= f;
  sim.geometry.ds /= f;
  sim.geometry.dt /= f;
  sim.geometry.sw *= f;
  sim.geometry.sh *= f;
  MeasuredSlides parts = measureSlides(lum, sim);
  fine = sim.geometry;
  return parts;
}

// What each camera pixel sees: its point on M's window, the factor from irradiance on M (A) or
// screen irradiance (B, through the albedo and cos^4) to its signal, and whether it sees the
// window at all.
struct CameraView {
  int width = 0, height = 0;
  ScreenMapping mapping;  // B
  std::vector<Vec2> screenAt;
  std::vector<float> vignette;
  std::vector<char> onScreen;
};

CameraView cameraView(const SimulationSpec& simIn, const CameraSimSpec& cam, int camW, int camH) {
  const LightFieldGeometry& g = simIn.geometry;
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  CameraView v;
  v.width = camW;
  v.height = camH;
  v.screenAt.resize(static_cast<size_t>(camW) * camH);
  v.vignette.assign(v.screenAt.size(), 1.0f);
  v.onScreen.assign(v.screenAt.size(), 1);
  if (simIn.setup != Setup::B) {
    for (int y = 0; y < camH; ++y)
      for (int x = 0; x < camW; ++x)
        v.screenAt[static_cast<size_t>(y) * camW + x] = {(x + 0.5) / camW * Wm,
                                                         (1 - (y + 0.5) / camH) * Hm};
    return v;
  }
  v.mapping = simulatedScreenMapping(g, cam, camW, camH);
  const Homography idealToScreen = v.mapping.screenToIdeal.inverse();
  parallelFor(0, camH, [&](int64_t y) {
    for (int x = 0; x < camW; ++x) {
      const size_t i = static_cast<size_t>(y) * camW + x;
      const Vec2 n = v.mapping.intrinsics.undistort({x + 0.5, static_cast<double>(y) + 0.5});
      v.screenAt[i] = idealToScreen.apply(v.mapping.intrinsics.toIdealPixel(n));
      v.vignette[i] = static_cast<float>(Intrinsics::cos4(n) * simIn.screenAlbedo / kPi);
      v.onScreen[i] = v.screenAt[i].x >= 0 && v.screenAt[i].y >= 0 && v.screenAt[i].x <= Wm &&
                      v.screenAt[i].y <= Hm;
    }
  });
  return v;
}

// Camera images in the capture's format: electrons clipped at the full well, through the
// simulated response for png8.
void writeCameraImage(const fs::path& path, const Image& electrons, const CameraSimSpec& cam) {
  const bool png8 = cam.format == "png8";
  const double pedestal = blackPedestal(cam);
  Image out(electrons.width(), electrons.height(), electrons.channels());
  for (size_t i = 0; i < out.data().size(); ++i) {
    const double x =
        std::clamp(static_cast<double>(electrons.data()[i]) / cam.fullWell + pedestal, 0.0, 1.0);
    out.data()[i] = static_cast<float>(png8 ? std::round(255 * simulatedResponse(x)) / 255 : x);
  }
  // Sensor noise barely compresses: zlib's fastest level writes a capture 1.8 times faster in 16 %
  // more bytes.
  if (cam.format == "png8")
    writePng(path, out, {.bitDepth = 8, .compression = 1});
  else if (cam.format == "png16")
    writePng(path, out, {.bitDepth = 16, .compression = 1});
  else if (cam.format == "tiff16")
    writeTiff(path, out, 16);
  else
    writeExr(path, out);
}

std::string imageExtension(const CameraSimSpec& cam) {
  return cam.format == "exr" ? ".exr" : cam.format == "tiff16" ? ".tif" : ".png";
}

// One view's slide photographed: the bracket's exposures written, their entries in capture.json
// returned, every exposure time used recorded in `times` (for the dark frames).
struct ShotToShoot {
  int m, n;
  std::string slide;
};
// A bracket of one signal image (electrons per unit relative exposure) photographed: its
// exposures written as NAME_k, their entries returned, their times added to `times`.
nlohmann::json photographBracket(const Image& signal, const std::string& name, uint64_t index,
                                 const CameraSimSpec& cam, double Xref, const fs::path& dir,
                                 std::vector<double>& times) {
  double imgPeak = 0;
  for (float s : signal.data()) imgPeak = std::max(imgPeak, static_cast<double>(s));
  // The bracket: the shortest exposure puts the brightest pixel at 70 % of the full well (below
  // the response's shoulder, where a recovered curve is least certain).
  const double Xs = imgPeak > 0 ? 0.7 * cam.fullWell / imgPeak : Xref;
  const double tShort = Xs * cam.aperture * cam.aperture / (cam.iso / 100);
  nlohmann::json exposures = nlohmann::json::array();
  Rng rng(cam.seed ^ 0xc0ffee, index);
  for (int k = 0; k < cam.exposures; ++k) {
    const double t = ladder(tShort * std::pow(cam.ratio, k) * 1.0001);
    const double X = t * (cam.iso / 100) / (cam.aperture * cam.aperture);
    Image e(signal.width(), signal.height(), signal.channels());
    for (size_t i = 0; i < e.data().size(); ++i) {
      double el = signal.data()[i] * X;
      if (cam.noise) {
        el += cam.darkRate * t;
        el += std::sqrt(std::max(el, 0.0)) * rng.normal() + cam.readNoise * rng.normal();
      }
      e.data()[i] = static_cast<float>(el);
    }
    const std::string file = fmt::format("{}_{}{}", name, k, imageExtension(cam));
    writeCameraImage(dir / file, e, cam);
    exposures.push_back({{"file", file}, {"time", t}});
    times.push_back(t);
  }
  return exposures;
}

nlohmann::json photographShot(const ShotToShoot& job, uint64_t index, const float* view,
                              const LightFieldGeometry& gf, const CameraView& cv,
                              const CameraSimSpec& cam, double K, double Xref, const fs::path& dir,
                              std::vector<double>& times) {
  const int camW = cv.width, camH = cv.height;
  Image signal(camW, camH, cam.channels);  // electrons per unit relative exposure
  for (int y = 0; y < camH; ++y)
    for (int x = 0; x < camW; ++x) {
      const size_t i = static_cast<size_t>(y) * camW + x;
      float e[3] = {0, 0, 0};
      if (cv.onScreen[i])
        sampleWindow(view, gf.W, gf.H, gf.ds, gf.dt, cv.screenAt[i].x, cv.screenAt[i].y, e);
      for (int c = 0; c < cam.channels; ++c)
        signal.at(x, y, c) =
            static_cast<float>(K * cv.vignette[i] * std::max(0.0f, e[cam.channels == 1 ? 1 : c]));
    }
  const std::string name = fmt::format("views/v{:02}_{:02}_{}", job.m, job.n, job.slide);
  return {{"view", {job.m, job.n}},
          {"slide", job.slide},
          {"exposures", photographBracket(signal, name, index, cam, Xref, dir, times)}};
}

// Dark frames, the shutter closed, one per exposure time, numbered from the shortest (so that
// the same seed gives the same files whatever order the views were photographed in).
nlohmann::json photographDarkFrames(const std::set<double>& times, int camW, int camH,
                                    const CameraSimSpec& cam, const fs::path& dir,
                                    uint64_t stream = 0xda4c) {
  nlohmann::json darks = nlohmann::json::array();
  int index = 0;
  for (const double t : times) {
    Rng rng(cam.seed ^ stream, static_cast<uint64_t>(index));
    Image e(camW, camH, cam.channels);
    for (float& x : e.data())
      x = static_cast<float>(cam.darkRate * t + std::sqrt(cam.darkRate * t) * rng.normal() +
                             cam.readNoise * rng.normal());
    const std::string name = fmt::format("dark/t{:02}{}", index, imageExtension(cam));
    writeCameraImage(dir / name, e, cam);
    darks.push_back({{"file", name}, {"time", t}});
    ++index;
  }
  return darks;
}

// Setup B's calibration: the intrinsics and 3 x 3 reference points in capture.json, and the
// photographed target (the lit screen with a dot on every reference point) as calibration.png.
void calibrateScreen(const SimulationSpec& simIn, const CameraView& cv, const fs::path& dir,
                     nlohmann::json& camera) {
  const LightFieldGeometry& g = simIn.geometry;
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  const Intrinsics& Kc = cv.mapping.intrinsics;
  camera["intrinsics"] = {
      {"focalLength", Kc.focal}, {"principalPoint", {Kc.cx, Kc.cy}}, {"k1", Kc.k1}, {"k2", Kc.k2}};
  nlohmann::json refs = nlohmann::json::array();
  std::vector<Vec2> pts;
  for (int b = 0; b <= 2; ++b)
    for (int a = 0; a <= 2; ++a) pts.push_back({a * 0.5 * Wm, b * 0.5 * Hm});
  for (Vec2 P : pts) {
    const Vec2 p = cv.mapping.toImage(P);
    refs.push_back({{"image", {p.x, p.y}},
                    {"screen", {fmt::format("{:.9g}m", P.x), fmt::format("{:.9g}m", P.y)}}});
  }
  camera["referencePoints"] = refs;
  Image target(cv.width, cv.height, 3);
  const double r = 0.02 * std::min(Wm, Hm);
  for (int y = 0; y < cv.height; ++y)
    for (int x = 0; x < cv.width; ++x) {
      const size_t i = static_cast<size_t>(y) * cv.width + x;
      double v = cv.onScreen[i] ? 0.6 * cv.vignette[i] * kPi / simIn.screenAlbedo : 0.05;
      for (Vec2 P : pts)
        if (std::hypot(cv.screenAt[i].x - P.x, cv.screenAt[i].y - P.y) < r) v = 0.02;
      for (int c = 0; c < 3; ++c) target.at(x, y, c) = static_cast<float>(simulatedResponse(v));
    }
  writePng(dir / "calibration.png", target, {.bitDepth = 8});
}

// The reference for `luxfield calibrate`: the same camera photographing a uniform irradiance E
// on the sensor (A) or on a screen of the capture's albedo (B, the whole frame), a bracket and
// its dark frames, described by reference.json.
void photographReference(const SimulationSpec& sim, const CameraView& cv, const CameraSimSpec& cam,
                         double K, double E, double Xref, double gain, uint64_t index) {
  const fs::path& dir = cam.referenceDir;
  fs::create_directories(dir);
  Image signal(cv.width, cv.height, cam.channels);
  for (int y = 0; y < cv.height; ++y)
    for (int x = 0; x < cv.width; ++x)
      for (int c = 0; c < cam.channels; ++c)
        signal.at(x, y, c) =
            static_cast<float>(K * cv.vignette[static_cast<size_t>(y) * cv.width + x] * E);
  std::vector<double> times;
  const nlohmann::json exposures =
      photographBracket(signal, "reference", index, cam, Xref, dir, times);
  nlohmann::json j = {
      {"format", "luxfield-reference"},
      {"version", 1},
      {"description",
       fmt::format("a uniform irradiance of {:.6g} W/m^2 on the {}, photographed by the "
                   "luxfield camera simulator",
                   E, sim.setup == Setup::B ? "screen" : "sensor")},
      {"setup", toString(sim.setup)},
      {"irradiance", E},
      {"exposures", nlohmann::json::array()},
      {"simulated", {{"gain", gain}, {"seed", cam.seed}}}};
  for (const auto& e : exposures)
    j["exposures"].push_back(
        {{"file", e["file"]}, {"time", e["time"]}, {"aperture", cam.aperture}, {"iso", cam.iso}});
  if (sim.setup == Setup::B) j["reflectance"] = sim.screenAlbedo;
  if (cam.noise) {
    fs::create_directories(dir / "dark");
    const std::set<double> darkTimes(times.begin(), times.end());
    nlohmann::json darks = photographDarkFrames(darkTimes, cv.width, cv.height, cam, dir, 0x4ef5);
    for (auto& d : darks) d["iso"] = cam.iso;
    j["darkFrames"] = darks;
  }
  writeTextFileAtomic(dir / "reference.json", j.dump(1) + "\n");
}

nlohmann::json geometryJson(const LightFieldGeometry& g) {
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  return {{"views", {g.Nu, g.Nv}},
          {"spacing", fmt::format("{:.12g}m", g.du)},
          {"gap", fmt::format("{:.12g}m", g.zS)},
          {"distance", fmt::format("{:.12g}m", g.d)},
          {"window", {fmt::format("{:.12g}m", Wm), fmt::format("{:.12g}m", Hm)}},
          {"resolution", {g.W, g.H}},
          {"centre", {fmt::format("{:.12g}m", g.centre.x), fmt::format("{:.12g}m", g.centre.y)}}};
}

// The reference's irradiance, checked before anything is photographed: its bracket must fit the
// camera's shutter speeds.
void checkReferenceExposure(const SimulationSpec& simIn, const CameraSimSpec& cam,
                            const CameraView& cv, double K, double peak, double referenceE) {
  const bool B = simIn.setup == Setup::B;
  if (!cam.referenceDir.empty()) {
    const double brightest =
        K * referenceE * *std::max_element(cv.vignette.begin(), cv.vignette.end());
    const double t = 0.7 * cam.fullWell / brightest * cam.aperture * cam.aperture / (cam.iso / 100);
    if (t < 1.0 / 8000 || t > 30)
      failParameter(
          "reference irradiance",
          "{:.4g} W/m^2 needs a {:.3g} s exposure at f/{} (the shutter has 1/8000 s to 30 s; "
          "the capture's brightest is {:.4g} W/m^2)",
          referenceE, t, cam.aperture, peak / (B ? simIn.screenAlbedo / kPi : 1.0));
  }
}

// Every view's slides photographed into DIR/views; their capture.json records, and the exposure
// times a dark frame is needed for.
std::vector<nlohmann::json> photographViews(const LightFieldGeometry& g,
                                            const LightFieldGeometry& gf,
                                            const MeasuredSlides& parts, const CameraView& cv,
                                            const CameraSimSpec& cam, const SimulationSpec& simIn,
                                            double K, double Xref, const fs::path& dir,
                                            std::vector<ShotToShoot>& jobs,
                                            std::set<double>& darkTimes, int& images) {
  const bool dual = simIn.prefilter == Prefilter::Dual;
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m)
      for (const char* s : dual ? std::vector<const char*>{"positive", "negative"}
                                : std::vector<const char*>{"open"})
        jobs.push_back({m, n, s});
  const size_t viewFloats = static_cast<size_t>(gf.W) * gf.H * 3;
  std::mutex darkMutex;
  std::vector<nlohmann::json> shotJson(jobs.size());
  Progress progress("write capture", static_cast<int64_t>(jobs.size()));
  std::atomic<int> written{0};
  parallelFor(0, static_cast<int64_t>(jobs.size()), [&](int64_t ji) {
    const ShotToShoot& job = jobs[static_cast<size_t>(ji)];
    const size_t v = static_cast<size_t>(job.n) * g.Nu + static_cast<size_t>(job.m);
    const float* view =
        (job.slide == "negative" ? parts.negative.data() : parts.positive.data()) + v * viewFloats;
    std::vector<double> times;
    shotJson[static_cast<size_t>(ji)] =
        photographShot(job, static_cast<uint64_t>(ji), view, gf, cv, cam, K, Xref, dir, times);
    written += static_cast<int>(times.size());
    if (cam.noise) {
      std::lock_guard lock(darkMutex);
      darkTimes.insert(times.begin(), times.end());
    }
    progress.advance();
  });
  progress.done();
  images = written;
  return shotJson;
}

// capture.json: the setup, the geometry, the camera with its gain and calibration, the frames and
// what was simulated.
nlohmann::json simulatedCaptureJson(const Luminaire& lum, const SimulationSpec& simIn,
                                    const CameraSimSpec& cam, const CameraView& cv,
                                    const MeasuredSlides& parts, double gain,
                                    const nlohmann::json& darks,
                                    const std::vector<nlohmann::json>& shotJson,
                                    const fs::path& dir) {
  const bool png8 = cam.format == "png8", B = simIn.setup == Setup::B;
  const bool dual = simIn.prefilter == Prefilter::Dual;
  const LightFieldGeometry& g = simIn.geometry;
  nlohmann::json camera = {{"response", png8 ? "debevec" : "linear"},
                           {"aperture", cam.aperture},
                           {"iso", cam.iso},
                           {"gain", gain},
                           {"model", fmt::format("luxfield camera simulator, {}", cam.format)}};
  if (cam.blackLevel > 0) camera["blackLevel"] = cam.blackLevel;
  if (!png8) camera["saturation"] = 0.999;
  if (B) calibrateScreen(simIn, cv, dir, camera);
  nlohmann::json j = {
      {"format", "luxfield-capture"},
      {"version", 1},
      {"description", fmt::format("{} photographed in setup {} by the luxfield camera simulator",
                                  lum.name(), toString(simIn.setup))},
      {"setup", toString(simIn.setup)},
      {"basis", simIn.basis},
      {"prefilter", toString(simIn.prefilter)},
      {"geometry", geometryJson(g)},
      {"camera", camera},
      {"darkFrames", darks},
      {"images", shotJson},
      {"simulated",
       {{"luminaire", lum.name()},
        {"parameters", lum.parameters()},
        {"seed", cam.seed},
        {"gain", gain},
        {"oversample", cam.oversample},
        {"samplingRelativeRmse", parts.relativeError},
        {"noise", cam.noise}}},
  };
  if (dual) {
    j["slides"] = {{"scalePositive", parts.scalePositive}, {"scaleNegative", parts.scaleNegative}};
    // The print they belong to (luxfield check compares them), or the exact signed filter.
    if (simIn.idealFilter)
      j["slides"]["ideal"] = true;
    else
      j["slides"]["dpi"] = simIn.printDpi;
  }
  if (B) j["screen"] = {{"albedo", simIn.screenAlbedo}};
  return j;
}

// The capture's brightest value: irradiance on M (A) or the screen's radiance (B).
double capturePeak(const MeasuredSlides& parts, const SimulationSpec& simIn) {
  double peak = 0;
  for (float v : parts.positive) peak = std::max(peak, static_cast<double>(v));
  for (float v : parts.negative) peak = std::max(peak, static_cast<double>(v));
  if (simIn.setup == Setup::B) peak *= simIn.screenAlbedo / kPi;
  if (!(peak > 0))
    failParameter("capture folder", "the luminaire sends no light through the filters");
  return peak;
}

// The camera's pixels: as given, or setup A's output times the oversampling, or 2000 x 2000 (B).
std::pair<int, int> cameraPixels(const CameraSimSpec& cam, const SimulationSpec& simIn) {
  const LightFieldGeometry& g = simIn.geometry;
  const bool B = simIn.setup == Setup::B;
  const int camW = cam.width > 0 ? cam.width : (B ? 2000 : g.W * cam.oversample);
  const int camH = cam.height > 0 ? cam.height : (B ? 2000 : g.H * cam.oversample);
  if (camW < 8 || camH < 8 || camW > 20000 || camH > 20000)
    failParameter("camera resolution", "{}x{} is out of range", camW, camH);

  return {camW, camH};
}

}  // namespace

CaptureSpec writeSimulatedCapture(const Luminaire& lum, const SimulationSpec& simIn,
                                  const CameraSimSpec& cam, const fs::path& dir,
                                  CameraSimReport* report) {
  const auto start = std::chrono::steady_clock::now();
  checkCameraSpec(cam, dir);
  const bool png8 = cam.format == "png8";
  const LightFieldGeometry& g = simIn.geometry;
  g.validate();
  const bool B = simIn.setup == Setup::B;
  const auto [camW, camH] = cameraPixels(cam, simIn);

  // 1. The irradiance through every slide, finer than the output.
  LightFieldGeometry gf;
  const MeasuredSlides parts = measureFine(lum, simIn, cam.oversample, gf);
  const auto measured = std::chrono::steady_clock::now();

  // 2. What each camera pixel sees per unit irradiance on M (A) or screen radiance (B).
  const CameraView cv = cameraView(simIn, cam, camW, camH);

  // 3. The sensor's sensitivity K: the brightest pixel of the whole capture reaches half the
  //    full well at t = 1/60 s, f/8, ISO 100.
  const double peak = capturePeak(parts, simIn);
  const double Xref = (1.0 / 60) * (cam.iso / 100) / (cam.aperture * cam.aperture);
  const double K = 0.5 * cam.fullWell / (peak * Xref);
  // The gain in the unit docs/CAPTURE.md defines: the linear value, 0 at the black level and (8
  // bits) 1 at code 128, per unit exposure per unit irradiance (A) or radiance (B).
  const double pedestal = blackPedestal(cam);
  const double norm = png8 ? inverseSimulatedResponse(128.0 / 255) - pedestal : 1.0;
  const double gain = K / (cam.fullWell * norm);

  // The reference's irradiance, checked before anything is photographed.
  const double referenceE = cam.referenceIrradiance > 0
                                ? cam.referenceIrradiance
                                : 0.25 * peak / (B ? simIn.screenAlbedo / kPi : 1.0);
  if (!cam.referenceDir.empty()) checkReferenceExposure(simIn, cam, cv, K, peak, referenceE);

  // 4. Every view's slides photographed, then the dark frames for the times used.
  fs::create_directories(dir / "views");
  fs::create_directories(dir / "dark");
  std::vector<ShotToShoot> jobs;
  std::set<double> darkTimes;
  int written = 0;
  const std::vector<nlohmann::json> shotJson =
      photographViews(g, gf, parts, cv, cam, simIn, K, Xref, dir, jobs, darkTimes, written);
  const nlohmann::json darks = photographDarkFrames(darkTimes, camW, camH, cam, dir);
  if (!cam.referenceDir.empty())
    photographReference(simIn, cv, cam, K, referenceE, Xref, gain, jobs.size());

  // 5. capture.json.
  const nlohmann::json j =
      simulatedCaptureJson(lum, simIn, cam, cv, parts, gain, darks, shotJson, dir);
  writeTextFileAtomic(dir / "capture.json", j.dump(1) + "\n");
  if (report) {
    report->images = written;
    report->darkFrames = static_cast<int>(darks.size());
    report->measureSeconds = std::chrono::duration<double>(measured - start).count();
    report->writeSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - measured).count();
    report->samplingError = parts.relativeError;
  }
  return readCapture(dir);
}

}  // namespace luxfield
