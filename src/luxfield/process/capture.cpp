#include "luxfield/process/capture.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <set>

#include "luxfield/basis/dual.h"
#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield {

using nlohmann::json;

// ---- capture.json ----------------------------------------------------------------------------

namespace {

// A JSON value with the file and key path it came from, for error messages.
struct Node {
  const json& j;
  std::string file, path;

  [[noreturn]] void error(const std::string& what) const { fail("{}: {}: {}", file, path.empty() ? "(top level)" : path, what); }
  bool has(const char* key) const { return j.is_object() && j.contains(key); }
  Node at(const char* key) const {
    if (!j.is_object()) error("must be an object");
    if (!j.contains(key)) fail("{}: {}: missing", file, path.empty() ? std::string(key) : path + "." + key);
    return {j.at(key), file, path.empty() ? std::string(key) : path + "." + key};
  }
  Node item(size_t i) const {
    if (!j.is_array() || i >= j.size()) error(fmt::format("needs an element [{}]", i));
    return {j.at(i), file, fmt::format("{}[{}]", path, i)};
  }
  size_t size() const {
    if (!j.is_array()) error("must be an array");
    return j.size();
  }
  double number() const {
    if (!j.is_number()) error(fmt::format("must be a number, got {}", j.dump()));
    const double v = j.get<double>();
    if (!std::isfinite(v)) error("must be finite");
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0)) error(fmt::format("must be > 0, got {}", v));
    return v;
  }
  int integer(int lo, int hi) const {
    if (!j.is_number_integer()) error(fmt::format("must be an integer, got {}", j.dump()));
    const auto v = j.get<long long>();
    if (v < lo || v > hi) error(fmt::format("must be in [{}, {}], got {}", lo, hi, v));
    return static_cast<int>(v);
  }
  std::string string() const {
    if (!j.is_string()) error(fmt::format("must be a string, got {}", j.dump()));
    return j.get<std::string>();
  }
  double length() const {
    try {
      return parsePositiveLength(string(), path);
    } catch (const Error& e) {
      error(e.what());
    }
  }
  double signedLength() const {
    try {
      return parseLength(string(), path);
    } catch (const Error& e) {
      error(e.what());
    }
  }
  void onlyKeys(std::initializer_list<const char*> keys) const {
    if (!j.is_object()) error("must be an object");
    for (const auto& item : j.items()) {
      const std::string& k = item.key();
      if (std::find_if(keys.begin(), keys.end(), [&](const char* a) { return k == a; }) == keys.end())
        fail("{}: {}: unknown key", file, path.empty() ? k : path + "." + k);
    }
  }
};

Vec2 pair2(const Node& n) {
  if (n.size() != 2) n.error("must be [x, y]");
  return {n.item(0).number(), n.item(1).number()};
}

}  // namespace

CaptureSpec readCapture(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail("{}: not a capture folder (no such directory)", dir.string());
  const fs::path file = dir / "capture.json";
  if (!fs::exists(file)) fail("{}: missing (every capture folder has one, docs/CAPTURE.md)", file.string());
  json j;
  try {
    j = json::parse(readTextFile(file));
  } catch (const json::exception& e) {
    fail("{}: not valid JSON ({})", file.string(), e.what());
  }
  const std::string fname = file.string();
  const Node root{j, fname, ""};
  root.onlyKeys({"format", "version", "setup", "basis", "prefilter", "geometry", "slides", "camera", "screen",
                 "darkFrames", "images", "description", "simulated"});
  CaptureSpec c;
  c.dir = dir;
  c.raw = j;
  if (root.at("format").string() != "luxfield-capture") root.at("format").error("must be \"luxfield-capture\"");
  if (root.at("version").integer(1, 1000) != 1) root.at("version").error("only version 1 is known");
  const std::string setup = root.at("setup").string();
  if (setup != "A" && setup != "B") root.at("setup").error(fmt::format("must be \"A\" or \"B\", got \"{}\"", setup));
  c.setup = setup == "A" ? Setup::A : Setup::B;
  if (root.has("basis")) c.basis = root.at("basis").string();
  if (root.has("prefilter")) c.prefilter = root.at("prefilter").string();
  try {
    (void)makeBasisPair(c.basis);
    (void)parsePrefilter(c.prefilter);
  } catch (const Error& e) {
    fail("{}: {}", fname, e.what());
  }

  // Geometry.
  {
    const Node g = root.at("geometry");
    g.onlyKeys({"views", "dualWidth", "spacing", "gap", "distance", "window", "resolution", "centre"});
    LightFieldGeometry& G = c.geometry;
    const Node views = g.at("views");
    if (views.size() != 2) views.error("must be [Nu, Nv]");
    G.Nu = views.item(0).integer(1, 4096);
    G.Nv = views.item(1).integer(1, 4096);
    if (g.has("dualWidth") == g.has("spacing")) g.error("give exactly one of dualWidth and spacing");
    const BasisPair pair = makeBasisPair(c.basis);
    G.du = G.dv = g.has("spacing") ? g.at("spacing").length() : g.at("dualWidth").length() / pair.dualWidthInSteps();
    G.zS = g.at("gap").length();
    G.d = g.at("distance").length();
    const Node win = g.at("window");
    if (win.size() != 2) win.error("must be [width, height] with units");
    const Node res = g.at("resolution");
    if (res.size() != 2) res.error("must be [W, H]");
    G.W = res.item(0).integer(1, 100000);
    G.H = res.item(1).integer(1, 100000);
    G.ds = win.item(0).length() / G.W;
    G.dt = win.item(1).length() / G.H;
    if (g.has("centre")) {
      const Node ce = g.at("centre");
      if (ce.size() != 2) ce.error("must be [x, y] with units");
      G.centre = {ce.item(0).signedLength(), ce.item(1).signedLength()};
    }
  }
  const bool dual = c.prefilter == "dual";
  if (root.has("slides")) {
    const Node s = root.at("slides");
    s.onlyKeys({"scalePositive", "scaleNegative", "dpi", "dualWidth"});
    c.scalePositive = s.at("scalePositive").positive();
    c.scaleNegative = s.at("scaleNegative").positive();
  } else if (dual) {
    root.error("slides: missing (the dual prefilter needs the slides' scale factors from `luxfield filters`)");
  }

  // Camera.
  double defAperture = 0, defIso = 0;
  {
    const Node cam = root.at("camera");
    cam.onlyKeys({"response", "smoothness", "aperture", "iso", "gain", "saturation", "underexposure", "intrinsics",
                  "screenCorners", "referencePoints", "model", "note"});
    c.response = cam.at("response").string();
    if (c.response != "debevec" && c.response != "robertson" && c.response != "linear")
      cam.at("response").error(fmt::format("must be debevec, robertson or linear, got \"{}\"", c.response));
    if (cam.has("smoothness")) c.smoothness = cam.at("smoothness").positive();
    if (cam.has("aperture")) defAperture = cam.at("aperture").positive();
    if (cam.has("iso")) defIso = cam.at("iso").positive();
    if (cam.has("gain")) c.gain = cam.at("gain").positive();
    c.saturation = cam.has("saturation") ? cam.at("saturation").number() : (c.response == "linear" ? 0.98 : 252);
    c.underexposure = cam.has("underexposure") ? cam.at("underexposure").number() : (c.response == "linear" ? 0.0 : 3);
    if (c.setup == Setup::B) {
      const Node k = cam.at("intrinsics");
      k.onlyKeys({"focalLength", "principalPoint", "k1", "k2"});
      c.intrinsics.focal = k.at("focalLength").positive();
      const Vec2 pp = pair2(k.at("principalPoint"));
      c.intrinsics.cx = pp.x;
      c.intrinsics.cy = pp.y;
      if (k.has("k1")) c.intrinsics.k1 = k.at("k1").number();
      if (k.has("k2")) c.intrinsics.k2 = k.at("k2").number();
      if (cam.has("screenCorners") == cam.has("referencePoints"))
        cam.error("give exactly one of screenCorners and referencePoints (Setup B)");
      const double Wm = c.geometry.W * c.geometry.ds, Hm = c.geometry.H * c.geometry.dt;
      if (cam.has("screenCorners")) {
        const Node corners = cam.at("screenCorners");
        if (corners.size() != 4) corners.error("must list 4 corners: bottom-left, bottom-right, top-right, top-left");
        const Vec2 sc[4] = {{0, 0}, {Wm, 0}, {Wm, Hm}, {0, Hm}};
        for (size_t i = 0; i < 4; ++i) {
          c.imagePoints.push_back(pair2(corners.item(i)));
          c.screenPoints.push_back(sc[i]);
        }
      } else {
        const Node refs = cam.at("referencePoints");
        if (refs.size() < 4) refs.error(fmt::format("needs at least 4 points, got {}", refs.size()));
        for (size_t i = 0; i < refs.size(); ++i) {
          const Node r = refs.item(i);
          r.onlyKeys({"image", "screen"});
          c.imagePoints.push_back(pair2(r.at("image")));
          const Node s = r.at("screen");
          if (s.size() != 2) s.error("must be [x, y] with units, from the window's bottom-left corner");
          c.screenPoints.push_back({s.item(0).signedLength(), s.item(1).signedLength()});
        }
      }
    } else if (cam.has("intrinsics") || cam.has("screenCorners") || cam.has("referencePoints")) {
      cam.error("intrinsics and screen points belong to Setup B");
    }
  }
  if (c.setup == Setup::B) {
    const Node s = root.at("screen");
    s.onlyKeys({"albedo", "size"});
    c.albedo = s.at("albedo").positive();
    if (c.albedo > 1) s.at("albedo").error("must be <= 1");
    if (s.has("size")) {
      const Node sz = s.at("size");
      if (sz.size() != 2) sz.error("must be [width, height] with units");
      c.screenSize = Vec2{sz.item(0).length(), sz.item(1).length()};
      const double Wm = c.geometry.W * c.geometry.ds, Hm = c.geometry.H * c.geometry.dt;
      if (Wm > c.screenSize->x * (1 + 1e-9) || Hm > c.screenSize->y * (1 + 1e-9))
        sz.error(fmt::format("the window ({} x {}) does not fit on the screen ({} x {})", formatLength(Wm),
                             formatLength(Hm), formatLength(c.screenSize->x), formatLength(c.screenSize->y)));
    }
  }

  auto checkFile = [&](const Node& n) {
    const fs::path rel = n.string();
    if (rel.empty()) n.error("empty file name");
    if (!fs::exists(dir / rel)) fail("{}: {}: image {} does not exist", fname, n.path, (dir / rel).string());
    return rel;
  };

  // Dark frames.
  if (root.has("darkFrames")) {
    const Node d = root.at("darkFrames");
    for (size_t i = 0; i < d.size(); ++i) {
      const Node f = d.item(i);
      f.onlyKeys({"file", "time", "iso"});
      CaptureDark dark{checkFile(f.at("file")), f.at("time").positive(), f.has("iso") ? f.at("iso").positive() : defIso};
      if (!(dark.iso > 0)) f.error("iso: missing (and no camera.iso default)");
      c.darks.push_back(dark);
    }
  }

  // Images and the grid.
  const Node imgs = root.at("images");
  std::map<std::pair<int, int>, std::set<std::string>> seen;
  for (size_t i = 0; i < imgs.size(); ++i) {
    const Node s = imgs.item(i);
    s.onlyKeys({"view", "slide", "exposures"});
    CaptureShot shot;
    const Node v = s.at("view");
    if (v.size() != 2) v.error("must be [m, n]");
    shot.m = v.item(0).integer(0, c.geometry.Nu - 1);
    shot.n = v.item(1).integer(0, c.geometry.Nv - 1);
    shot.slide = s.at("slide").string();
    if (dual ? (shot.slide != "positive" && shot.slide != "negative") : shot.slide != "open")
      s.at("slide").error(dual ? fmt::format("must be positive or negative for the dual prefilter, got \"{}\"", shot.slide)
                               : fmt::format("must be open for the {} prefilter, got \"{}\"", c.prefilter, shot.slide));
    if (!seen[{shot.m, shot.n}].insert(shot.slide).second)
      s.error(fmt::format("view [{}, {}] has a second {} slide", shot.m, shot.n, shot.slide));
    const Node ex = s.at("exposures");
    if (ex.size() < 1) ex.error("needs at least one exposure");
    if (c.response != "linear" && ex.size() < 2)
      ex.error(fmt::format("needs at least 2 bracketed exposures for the {} response", c.response));
    for (size_t k = 0; k < ex.size(); ++k) {
      const Node e = ex.item(k);
      e.onlyKeys({"file", "time", "aperture", "iso"});
      CaptureExposure x;
      x.file = checkFile(e.at("file"));
      x.time = e.at("time").positive();
      x.aperture = e.has("aperture") ? e.at("aperture").positive() : defAperture;
      x.iso = e.has("iso") ? e.at("iso").positive() : defIso;
      if (!(x.aperture > 0)) e.error("aperture: missing (and no camera.aperture default)");
      if (!(x.iso > 0)) e.error("iso: missing (and no camera.iso default)");
      if (!c.darks.empty()) {
        const bool found = std::any_of(c.darks.begin(), c.darks.end(), [&](const CaptureDark& d) {
          return std::abs(d.time - x.time) <= 1e-6 * x.time && d.iso == x.iso;
        });
        if (!found) e.error(fmt::format("no dark frame for time {} s at ISO {} (add one to darkFrames)", x.time, x.iso));
      }
      shot.exposures.push_back(x);
    }
    c.shots.push_back(std::move(shot));
  }
  for (int n = 0; n < c.geometry.Nv; ++n)
    for (int m = 0; m < c.geometry.Nu; ++m) {
      const auto& slides = seen[{m, n}];
      const std::vector<std::string> wanted = dual ? std::vector<std::string>{"positive", "negative"} : std::vector<std::string>{"open"};
      for (const std::string& want : wanted)
        if (!slides.count(want)) fail("{}: images: view [{}, {}] has no {} slide (the grid is {} x {})", fname, m, n, want,
                                      c.geometry.Nu, c.geometry.Nv);
    }
  return c;
}

void writeCaptureJson(const CaptureSpec& c) {
  writeTextFileAtomic(c.dir / "capture.json", c.raw.dump(1) + "\n");
}

// ---- Setup B's camera mapping ----------------------------------------------------------------

Vec2 ScreenMapping::toImage(Vec2 screen) const { return intrinsics.distort(normalised(screen)); }
Vec2 ScreenMapping::normalised(Vec2 screen) const { return intrinsics.fromIdealPixel(screenToIdeal.apply(screen)); }
Vec2 ScreenMapping::toScreen(Vec2 pixel) const {
  return screenToIdeal.inverse().apply(intrinsics.toIdealPixel(intrinsics.undistort(pixel)));
}

ScreenMapping fitScreenMapping(const Intrinsics& K, const std::vector<Vec2>& imagePoints,
                               const std::vector<Vec2>& screenPoints) {
  std::vector<Vec2> ideal;
  for (Vec2 p : imagePoints) ideal.push_back(K.toIdealPixel(K.undistort(p)));
  ScreenMapping m{K, fitHomography(screenPoints, ideal), 0};
  double sq = 0;
  for (size_t i = 0; i < imagePoints.size(); ++i) {
    const Vec2 d = m.toImage(screenPoints[i]) - imagePoints[i];
    sq += d.x * d.x + d.y * d.y;
  }
  m.rmsResidual = std::sqrt(sq / static_cast<double>(imagePoints.size()));
  return m;
}

// ---- Processing ------------------------------------------------------------------------------

namespace {

// Camera images as the merge wants them: 8-bit codes (0..255) for a nonlinear response, raw
// values for linear inputs. Problems name the file.
Image loadCameraImage(const fs::path& path, bool linear, int& width, int& height, std::mutex& sizeMutex) {
  const std::string ext = lowerExtension(path);
  // The size from the header first: an image of another size (or a huge one) is refused before
  // anything is decoded.
  const ImageHeader header = readImageHeader(path);
  {
    std::lock_guard lock(sizeMutex);
    if (width != 0 && (header.width != width || header.height != height))
      fail("{}: {}x{} pixels, but the other images of this capture are {}x{}", path.string(), header.width, header.height,
           width, height);
  }
  Image img;
  int bits = 32;
  if (ext == ".png") {
    PngInfo info;
    img = readPng(path, &info);
    bits = info.bitDepth;
  } else if (ext == ".tif" || ext == ".tiff") {
    TiffInfo info;
    img = readTiff(path, &info);
    bits = info.isFloat ? 32 : info.bitDepth;
  } else if (ext == ".exr") {
    img = readExr(path);
  } else {
    fail("{}: unsupported camera image type '{}' (PNG, TIFF or EXR)", path.string(), ext);
  }
  if (img.channels() != 1 && img.channels() != 3)
    fail("{}: {} channels (camera images are grey or RGB)", path.string(), img.channels());
  if (!linear && bits != 8)
    fail("{}: {}-bit image, but the response is recovered from 8-bit images (use camera.response \"linear\" for "
         "linear 16-bit or float inputs)", path.string(), bits == 32 ? 32 : bits);
  if (!linear)
    for (float& v : img.data()) v = std::round(v * 255.0f);
  {
    std::lock_guard lock(sizeMutex);
    if (width == 0) {
      width = img.width();
      height = img.height();
    } else if (img.width() != width || img.height() != height) {
      fail("{}: {}x{} pixels, but the other images of this capture are {}x{}", path.string(), img.width(), img.height(),
           width, height);
    }
  }
  return img;
}

// Box-filter resampling weights of n input cells onto m output cells covering the same extent:
// each output cell averages the input cells it overlaps, weighted by the overlap.
struct BoxWeights {
  std::vector<std::vector<std::pair<int, double>>> w;
  BoxWeights(int in, int out) : w(static_cast<size_t>(out)) {
    const double r = static_cast<double>(in) / out;
    for (int o = 0; o < out; ++o) {
      const double a = o * r, b = (o + 1) * r;
      for (int i = static_cast<int>(std::floor(a)); i < std::min(in, static_cast<int>(std::ceil(b))); ++i) {
        const double ov = std::min(b, i + 1.0) - std::max(a, static_cast<double>(i));
        if (ov > 1e-12) w[static_cast<size_t>(o)].push_back({i, ov / r});
      }
    }
  }
};

}  // namespace

LightField processCapture(const CaptureSpec& spec, const ProcessOptions& opt, ProcessReport* report) {
  const auto start = std::chrono::steady_clock::now();
  ProcessReport rep;
  LightFieldGeometry g = spec.geometry;
  const std::string responseMethod = opt.response.empty() ? spec.response : opt.response;
  if (responseMethod != "debevec" && responseMethod != "robertson" && responseMethod != "linear")
    failParameter("response", "debevec, robertson or linear, got '{}'", responseMethod);
  const bool linear = responseMethod == "linear";
  if (linear != (spec.response == "linear"))
    failParameter("response", "{}: {}'s images are {}", responseMethod, (spec.dir / "capture.json").string(),
         spec.response == "linear" ? "linear (no response to recover)" : "nonlinear (their response must be recovered)");
  if (opt.resolution) {
    const auto [w, h] = *opt.resolution;
    if (w < 1 || h < 1) failParameter("resolution", "{}x{} is not a resolution", w, h);
    g.ds = g.ds * g.W / w;
    g.dt = g.dt * g.H / h;
    g.W = w;
    g.H = h;
    rep.notes.push_back(fmt::format("resolution: {} x {} pixels over the same window", w, h));
  }
  if (opt.snapPitch) {
    if (spec.setup != Setup::B) failParameter("snap pitch", "only Setup B's screen can be resampled at another pitch");
    for (auto [pitch, count, step, axis] :
         {std::tuple{&g.ds, &g.W, g.du, "s"}, std::tuple{&g.dt, &g.H, g.dv, "t"}}) {
      const double size = *pitch * *count;
      const double n = std::max(1.0, std::round(step / *pitch));
      *pitch = step / n;
      *count = std::max(1, static_cast<int>(std::lround(size / *pitch)));
      rep.notes.push_back(fmt::format("snap pitch: pitch along {} {} ({} pixels, window {})", axis, formatLength(*pitch),
                                      *count, formatLength(*pitch * *count)));
    }
  }
  try {
    g.sw = movingWindowShift(g.du, g.ds, "s");
    g.sh = movingWindowShift(g.dv, g.dt, "t");
    g.validate();
  } catch (const Error& e) {
    fail("{}: {}", (spec.dir / "capture.json").string(), e.what());
  }
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);

  // Dark frames, loaded once each.
  int camW = 0, camH = 0;
  std::mutex sizeMutex;
  std::vector<Image> darkImages(spec.darks.size());
  parallelFor(0, static_cast<int64_t>(spec.darks.size()), [&](int64_t i) {
    darkImages[static_cast<size_t>(i)] = loadCameraImage(spec.dir / spec.darks[static_cast<size_t>(i)].file, linear, camW, camH, sizeMutex);
  });
  auto darkFor = [&](const CaptureExposure& x) -> const Image* {
    for (size_t i = 0; i < spec.darks.size(); ++i)
      if (std::abs(spec.darks[i].time - x.time) <= 1e-6 * x.time && spec.darks[i].iso == x.iso) return &darkImages[i];
    return nullptr;
  };
  rep.darkFrames = static_cast<int>(spec.darks.size());
  if (spec.darks.empty()) rep.notes.push_back("no dark frames: dark current is not subtracted");

  auto loadShots = [&](const CaptureShot& shot, std::vector<Shot>& shots, std::vector<const Image*>& darks) {
    for (const CaptureExposure& x : shot.exposures) {
      shots.push_back({loadCameraImage(spec.dir / x.file, linear, camW, camH, sizeMutex), x.relative()});
      if (!spec.darks.empty()) darks.push_back(darkFor(x));
    }
  };

  // 1. The response, from pixels of up to 24 brackets spread over the capture (views differ in
  //    brightness, so together they cover the codes better than any one).
  ResponseCurve response;
  if (!linear && opt.knownResponse) {
    response = *opt.knownResponse;
    rep.notes.push_back(fmt::format("response: the given {} curve", response.method));
  } else if (!linear) {
    const size_t count = std::min<size_t>(24, spec.shots.size());
    ResponseSamples data;
    std::mutex dataMutex;
    const bool debevec = responseMethod == "debevec";
    const int perBracket = debevec ? std::max(16, 400 / static_cast<int>(count)) : std::max(200, 40000 / static_cast<int>(count));
    parallelFor(0, static_cast<int64_t>(count), [&](int64_t b) {
      const CaptureShot& shot = spec.shots[static_cast<size_t>(b) * spec.shots.size() / count];
      std::vector<Shot> shots;
      std::vector<const Image*> darks;
      loadShots(shot, shots, darks);
      ResponseSamples local;
      try {
        local.add(shots, perBracket, debevec, static_cast<uint64_t>(b) + 1);
      } catch (const Error& e) {
        fail("{}: {}", (spec.dir / shot.exposures.front().file).string(), e.what());
      }
      std::lock_guard lock(dataMutex);
      for (int c = 0; c < 3; ++c)
        for (auto& s : local.series[static_cast<size_t>(c)]) data.series[static_cast<size_t>(c)].push_back(std::move(s));
      ++data.brackets;
    });
    const ResponseOptions ro{.smoothness = spec.smoothness};
    try {
      response = debevec ? recoverResponseDebevec(data, ro) : recoverResponseRobertson(data, ro);
    } catch (const Error& e) {
      fail("{}: {}", (spec.dir / "capture.json").string(), e.what());
    }
    rep.notes.push_back(fmt::format("response: {} from {} pixels of {} brackets", responseMethod,
                                    data.series[1].size(), data.brackets));
  } else {
    rep.notes.push_back("response: linear inputs, no response recovery");
  }
  rep.response = responseMethod;
  const MergeOptions mo{.underexposed = spec.underexposure, .saturated = spec.saturation, .linearInputs = linear,
                        .weighting = opt.weighting};

  // 2. Setup B: the camera mapping and, per output sample, its image position and cos^4.
  ScreenMapping mapping;
  struct Sample {
    Vec2 pixel;
    double factor;  // E = factor * merged value
  };
  std::vector<Sample> samples;
  int S = 1;
  const double gain = spec.gain > 0 ? spec.gain : 1;
  if (spec.gain <= 0) rep.notes.push_back("no camera.gain: the light field is in relative units");
  auto setupB = [&] {
    mapping = fitScreenMapping(spec.intrinsics, spec.imagePoints, spec.screenPoints);
    rep.homographyRmsPixels = mapping.rmsResidual;
    rep.notes.push_back(fmt::format("rectification: homography from {} reference points, RMS residual {:.3f} px",
                                    spec.imagePoints.size(), mapping.rmsResidual));
    const Vec2 c{0.5 * g.W * g.ds, 0.5 * g.H * g.dt};
    const Vec2 p0 = mapping.toImage(c);
    const Vec2 ps = mapping.toImage(c + Vec2{g.ds, 0}) - p0, pt = mapping.toImage(c + Vec2{0, g.dt}) - p0;
    const double span = std::max(std::hypot(ps.x, ps.y), std::hypot(pt.x, pt.y));
    S = opt.supersample > 0 ? opt.supersample : std::clamp(static_cast<int>(std::ceil(span)), 1, 16);
    rep.notes.push_back(fmt::format("rectification: {} x {} samples per output pixel ({:.1f} camera pixels across one)", S, S, span));
    samples.resize(W * H * static_cast<size_t>(S * S));
    size_t outside = 0;
    for (size_t j = 0; j < H; ++j)
      for (size_t k = 0; k < W; ++k)
        for (int b = 0; b < S; ++b)
          for (int a = 0; a < S; ++a) {
            const Vec2 X{(static_cast<double>(k) + (a + 0.5) / S) * g.ds, (static_cast<double>(j) + (b + 0.5) / S) * g.dt};
            const Vec2 n = mapping.normalised(X);
            Sample& s = samples[((j * W + k) * static_cast<size_t>(S) + static_cast<size_t>(b)) * static_cast<size_t>(S) + static_cast<size_t>(a)];
            s.pixel = mapping.intrinsics.distort(n);
            // value = gain * L * cos^4, L = albedo E / pi.
            s.factor = kPi / (spec.albedo * gain * Intrinsics::cos4(n) * S * S);
            if (s.pixel.x < 0 || s.pixel.y < 0 || s.pixel.x > camW || s.pixel.y > camH) ++outside;
          }
    if (outside > 0)
      fail("{}: {} of the window's samples fall outside the {}x{} camera image: check screenCorners/referencePoints "
           "and the intrinsics", (spec.dir / "capture.json").string(), outside, camW, camH);
  };

  // 3. Every view: merge, correct, resample; E = sP E+ - sN E-.
  std::vector<float> views(g.viewCount() * W * H * 3, 0.0f);
  std::atomic<size_t> sat{0}, under{0}, pixels{0};
  std::atomic<int> images{0};
  std::once_flag bOnce;
  Progress progress("process", static_cast<int64_t>(spec.shots.size()));
  const bool dual = spec.prefilter == "dual";
  parallelFor(0, static_cast<int64_t>(spec.shots.size()), [&](int64_t si) {
    const CaptureShot& shot = spec.shots[static_cast<size_t>(si)];
    std::vector<Shot> shots;
    std::vector<const Image*> darks;
    loadShots(shot, shots, darks);
    images += static_cast<int>(shots.size());
    MergeStats ms;
    Image hdr = mergeHdr(shots, response, darks, mo, &ms);
    shots.clear();
    sat += ms.saturatedEverywhere;
    under += ms.underexposedEverywhere;
    pixels += ms.pixels;
    if (opt.median5x5) hdr = median5x5(hdr);
    const double sign = !dual ? 1.0 : shot.slide == "positive" ? spec.scalePositive : -spec.scaleNegative;
    const size_t v = static_cast<size_t>(shot.n) * static_cast<size_t>(g.Nu) + static_cast<size_t>(shot.m);
    std::vector<double> E(W * H * 3, 0.0);
    if (spec.setup == Setup::B) {
      std::call_once(bOnce, setupB);
      for (size_t p = 0; p < W * H; ++p)
        for (size_t q = 0; q < static_cast<size_t>(S * S); ++q) {
          const Sample& s = samples[p * static_cast<size_t>(S * S) + q];
          float val[3] = {0, 0, 0};
          sampleBilinear(hdr, s.pixel, val);
          for (int c = 0; c < 3; ++c) E[p * 3 + static_cast<size_t>(c)] += s.factor * val[c];
        }
    } else {
      // Setup A: the sensor is M; image row 0 is the window's top row.
      const BoxWeights wx(hdr.width(), g.W), wy(hdr.height(), g.H);
      for (size_t j = 0; j < H; ++j)
        for (size_t k = 0; k < W; ++k)
          for (const auto& [y, ay] : wy.w[H - 1 - j])
            for (const auto& [x, ax] : wx.w[k])
              for (int c = 0; c < 3; ++c)
                E[(j * W + k) * 3 + static_cast<size_t>(c)] += ay * ax * hdr.at(x, y, hdr.channels() == 1 ? 0 : c) / gain;
    }
    float* out = &views[v * W * H * 3];
    {
      static std::mutex accumulate;
      std::lock_guard lock(accumulate);
      for (size_t i = 0; i < W * H * 3; ++i) out[i] += static_cast<float>(sign * E[i]);
    }
    progress.advance();
  });
  progress.done();
  rep.views = static_cast<int>(g.viewCount());
  rep.images = images;
  rep.pixels = pixels;
  rep.saturatedEverywhere = sat;
  rep.underexposedEverywhere = under;
  rep.notes.push_back(fmt::format("{} views from {} images and {} dark frames; camera {}x{} -> {}x{} per view", rep.views,
                                  rep.images, rep.darkFrames, camW, camH, g.W, g.H));
  rep.notes.push_back(fmt::format("rejected: {} pixels saturated in every exposure (lower bounds kept), {} too dark in "
                                  "every exposure, of {}", rep.saturatedEverywhere, rep.underexposedEverywhere, rep.pixels));
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  LightFieldInfo info;
  info.basis = spec.basis;
  info.dualSpec = makeBasisPair(spec.basis).dual.spec;
  info.prefilter = spec.prefilter;
  info.unit = spec.gain > 0 ? "W/m^2" : "relative";
  info.description = fmt::format("processed from the capture folder {} (setup {})", spec.dir.filename().string(),
                                 toString(spec.setup));
  info.provenance = {{"capture", spec.dir.string()},
                     {"processing",
                      {{"response", responseMethod},
                       {"median5x5", opt.median5x5},
                       {"images", rep.images},
                       {"darkFrames", rep.darkFrames},
                       {"homographyRmsPixels", rep.homographyRmsPixels},
                       {"notes", rep.notes}}}};
  if (spec.raw.contains("simulated")) info.provenance["simulated"] = spec.raw["simulated"];
  if (report) *report = rep;
  return LightField(g, info, views);
}

}  // namespace luxfield
