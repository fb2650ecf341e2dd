#include "luxfield/capture/format.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "luxfield/basis/dual.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/units.h"

namespace luxfield {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr EnumNames<Setup, 2> kSetupNames{"setup", {{{Setup::A, "A"}, {Setup::B, "B"}}}};
std::string toString(Setup s) { return kSetupNames.name(s); }
Setup parseSetup(const std::string& s) { return kSetupNames.parse(s); }

constexpr EnumNames<ResponseMethod, 3> kResponseNames{"response",
                                                      {{{ResponseMethod::Debevec, "debevec"},
                                                        {ResponseMethod::Robertson, "robertson"},
                                                        {ResponseMethod::Linear, "linear"}}}};
std::string toString(ResponseMethod m) { return kResponseNames.name(m); }
ResponseMethod parseResponseMethod(const std::string& s) { return kResponseNames.parse(s); }

// ---- capture.json ----------------------------------------------------------------------------

namespace {

Vec2 pair2(const JsonNode& n) {
  if (n.size() != 2) n.error("must be [x, y]");
  return {n.item(0).number(), n.item(1).number()};
}

}  // namespace

namespace {

// The steps of readCapture, one section of capture.json each.

LightFieldGeometry readGeometry(const JsonNode& g, const std::string& basis) {
  g.onlyKeys(
      {"views", "dualWidth", "spacing", "gap", "distance", "window", "resolution", "centre"});
  LightFieldGeometry G;
  const JsonNode views = g.at("views");
  if (views.size() != 2) views.error("must be [Nu, Nv]");
  G.Nu = views.item(0).integer(1, 4096);
  G.Nv = views.item(1).integer(1, 4096);
  if (g.has("dualWidth") == g.has("spacing")) g.error("give exactly one of dualWidth and spacing");
  const BasisPair pair = makeBasisPair(basis);
  // The geometry's lengths are at most 1000 m (LightFieldGeometry::validate): refused here
  // naming the key.
  auto bounded = [](const JsonNode& n) {
    const double v = n.length();
    if (v > 1000) n.error(fmt::format("{} is beyond the geometry's 1000 m", formatLength(v)));
    return v;
  };
  G.du = G.dv = g.has("spacing") ? bounded(g.at("spacing"))
                                 : bounded(g.at("dualWidth")) / pair.dualWidthInSteps();
  G.zS = bounded(g.at("gap"));
  G.d = bounded(g.at("distance"));
  const JsonNode win = g.at("window");
  if (win.size() != 2) win.error("must be [width, height] with units");
  const JsonNode res = g.at("resolution");
  if (res.size() != 2) res.error("must be [W, H]");
  G.W = res.item(0).integer(1, 100000);
  G.H = res.item(1).integer(1, 100000);
  G.ds = win.item(0).length() / G.W;
  G.dt = win.item(1).length() / G.H;
  if (g.has("centre")) {
    const JsonNode ce = g.at("centre");
    if (ce.size() != 2) ce.error("must be [x, y] with units");
    G.centre = {ce.item(0).signedLength(), ce.item(1).signedLength()};
  }
  return G;
}

// The points fit a homography (not collinear, not repeated), with the intrinsics' distortion
// undone: what `process` and `calibrate` fit, refused here naming the key.
void checkScreenMapping(const JsonNode& points, const CaptureSpec& c) {
  try {
    (void)fitScreenMapping(c.intrinsics, c.imagePoints, c.screenPoints);
  } catch (const Error& e) {
    points.error(e.what());
  }
}

// Setup B: the points that tie the camera image to the window (its corners or reference points).
void readScreenPoints(const JsonNode& cam, CaptureSpec& c) {
  if (cam.has("screenCorners") == cam.has("referencePoints"))
    cam.error("give exactly one of screenCorners and referencePoints (Setup B)");
  const double Wm = c.geometry.W * c.geometry.ds, Hm = c.geometry.H * c.geometry.dt;
  if (cam.has("screenCorners")) {
    const JsonNode corners = cam.at("screenCorners");
    if (corners.size() != 4)
      corners.error("must list 4 corners: bottom-left, bottom-right, top-right, top-left");
    const Vec2 sc[4] = {{0, 0}, {Wm, 0}, {Wm, Hm}, {0, Hm}};
    for (size_t i = 0; i < 4; ++i) {
      c.imagePoints.push_back(pair2(corners.item(i)));
      c.screenPoints.push_back(sc[i]);
    }
    checkScreenMapping(corners, c);
    return;
  }
  const JsonNode refs = cam.at("referencePoints");
  if (refs.size() < 4) refs.error(fmt::format("needs at least 4 points, got {}", refs.size()));
  for (size_t i = 0; i < refs.size(); ++i) {
    const JsonNode r = refs.item(i);
    r.onlyKeys({"image", "screen"});
    c.imagePoints.push_back(pair2(r.at("image")));
    const JsonNode s = r.at("screen");
    if (s.size() != 2) s.error("must be [x, y] with units, from the window's bottom-left corner");
    c.screenPoints.push_back({s.item(0).signedLength(), s.item(1).signedLength()});
  }
  checkScreenMapping(refs, c);
}

// The camera section; the per-shot defaults (aperture, ISO) go to `defaults`.
struct ShotDefaults {
  double aperture = 0, iso = 0;
};
// camera.responseCurve: a response file beside capture.json, for 8-bit images only.
void readResponseCurve(const JsonNode& r, bool linear, CaptureSpec& c) {
  if (linear) r.error("a response curve belongs to 8-bit images (camera.response is \"linear\")");
  c.responseCurve = r.string();
  if (c.responseCurve.empty()) r.error("empty file name");
  if (!fs::is_regular_file(c.dir / c.responseCurve))
    r.error(fmt::format("{} does not exist", (c.dir / c.responseCurve).string()));
  std::error_code ec;
  if (fs::equivalent(c.dir / c.responseCurve, c.dir / "capture.json", ec))
    r.error(
        fmt::format("\"{}\" is capture.json itself, not a response file (luxfield calibrate "
                    "writes response.json)",
                    c.responseCurve.string()));
}

ShotDefaults readCamera(const JsonNode& cam, CaptureSpec& c) {
  cam.onlyKeys({"response", "smoothness", "aperture", "iso", "gain", "blackLevel", "responseCurve",
                "saturation", "underexposure", "intrinsics", "screenCorners", "referencePoints",
                "model", "note"});
  ShotDefaults d;
  {
    const JsonNode response = cam.at("response");
    const std::string name = response.string();
    try {
      c.response = parseResponseMethod(name);
    } catch (const Error&) {
      response.error(fmt::format("must be debevec, robertson or linear, got \"{}\"", name));
    }
  }
  const bool linear = c.response == ResponseMethod::Linear;
  if (cam.has("smoothness")) c.smoothness = cam.at("smoothness").positive();
  if (cam.has("aperture")) d.aperture = cam.at("aperture").positive();
  if (cam.has("iso")) d.iso = cam.at("iso").positive();
  if (cam.has("gain")) c.gain = cam.at("gain").between(kMinGain, kMaxGain);
  if (cam.has("blackLevel")) {
    const JsonNode b = cam.at("blackLevel");
    c.blackLevel = b.number();
    if (c.blackLevel < 0)
      b.error(fmt::format("must be >= 0 (the code of no light), got {}", c.blackLevel));
    if (!linear && c.blackLevel >= 64)
      b.error(fmt::format("{} is not an 8-bit black level (the code of no light, below 64)",
                          c.blackLevel));
  }
  if (cam.has("responseCurve")) readResponseCurve(cam.at("responseCurve"), linear, c);
  c.saturation = cam.has("saturation") ? cam.at("saturation").number() : (linear ? 0.98 : 252);
  // Underexposed: at or below this code; for 8 bits 3 codes above the black level by default.
  c.underexposure = cam.has("underexposure") ? cam.at("underexposure").number()
                                             : (linear ? 0.0 : c.blackLevel + 3);
  if (!linear && c.underexposure >= c.saturation)
    cam.error(
        fmt::format("underexposure {} is not below saturation {}", c.underexposure, c.saturation));
  if (c.setup != Setup::B) {
    if (cam.has("intrinsics") || cam.has("screenCorners") || cam.has("referencePoints"))
      cam.error("intrinsics and screen points belong to Setup B");
    return d;
  }
  const JsonNode k = cam.at("intrinsics");
  k.onlyKeys({"focalLength", "principalPoint", "k1", "k2"});
  c.intrinsics.focal = k.at("focalLength").positive();
  const Vec2 pp = pair2(k.at("principalPoint"));
  c.intrinsics.cx = pp.x;
  c.intrinsics.cy = pp.y;
  if (k.has("k1")) c.intrinsics.k1 = k.at("k1").number();
  if (k.has("k2")) c.intrinsics.k2 = k.at("k2").number();
  readScreenPoints(cam, c);
  return d;
}

void readScreen(const JsonNode& s, CaptureSpec& c) {
  s.onlyKeys({"albedo", "size"});
  c.albedo = s.at("albedo").positive();
  if (c.albedo > 1) s.at("albedo").error("must be <= 1");
  if (!s.has("size")) return;
  const JsonNode sz = s.at("size");
  if (sz.size() != 2) sz.error("must be [width, height] with units");
  c.screenSize = Vec2{sz.item(0).length(), sz.item(1).length()};
  const double Wm = c.geometry.W * c.geometry.ds, Hm = c.geometry.H * c.geometry.dt;
  if (Wm > c.screenSize->x * (1 + 1e-9) || Hm > c.screenSize->y * (1 + 1e-9))
    sz.error(fmt::format("the window ({} x {}) does not fit on the screen ({} x {})",
                         formatLength(Wm), formatLength(Hm), formatLength(c.screenSize->x),
                         formatLength(c.screenSize->y)));
}

// A file named in capture.json, relative to the folder, that must exist.
fs::path existingFile(const JsonNode& n, const fs::path& dir) {
  const fs::path rel = n.string();
  if (rel.empty()) n.error("empty file name");
  if (!fs::exists(dir / rel))
    fail("{}: {}: image {} does not exist", n.file(), n.path(), (dir / rel).string());
  return rel;
}

std::vector<CaptureDark> readDarkFrames(const JsonNode& d, const fs::path& dir,
                                        const ShotDefaults& defaults) {
  std::vector<CaptureDark> darks;
  for (size_t i = 0; i < d.size(); ++i) {
    const JsonNode f = d.item(i);
    f.onlyKeys({"file", "time", "iso"});
    CaptureDark dark{existingFile(f.at("file"), dir), f.at("time").positive(),
                     f.has("iso") ? f.at("iso").positive() : defaults.iso};
    if (!(dark.iso > 0)) f.error("iso: missing (and no camera.iso default)");
    darks.push_back(dark);
  }
  return darks;
}

CaptureExposure readExposure(const JsonNode& e, const CaptureSpec& c,
                             const ShotDefaults& defaults) {
  e.onlyKeys({"file", "time", "aperture", "iso"});
  CaptureExposure x;
  x.file = existingFile(e.at("file"), c.dir);
  x.time = e.at("time").positive();
  x.aperture = e.has("aperture") ? e.at("aperture").positive() : defaults.aperture;
  x.iso = e.has("iso") ? e.at("iso").positive() : defaults.iso;
  if (!(x.aperture > 0)) e.error("aperture: missing (and no camera.aperture default)");
  if (!(x.iso > 0)) e.error("iso: missing (and no camera.iso default)");
  if (!c.darks.empty()) {
    const bool found = std::any_of(c.darks.begin(), c.darks.end(),
                                   [&](const CaptureDark& d) { return d.matches(x); });
    if (!found)
      e.error(fmt::format("no dark frame for time {} s at ISO {} (add one to darkFrames)", x.time,
                          x.iso));
  }
  return x;
}

// The slides a view needs for the prefilter.
std::vector<std::string> slidesOfView(bool dual) {
  return dual ? std::vector<std::string>{"positive", "negative"} : std::vector<std::string>{"open"};
}

// Every shot, each view's slides exactly once, and the grid complete.
std::vector<CaptureShot> readShots(const JsonNode& imgs, const CaptureSpec& c,
                                   const ShotDefaults& defaults) {
  const bool dual = c.prefilter == Prefilter::Dual;
  std::vector<CaptureShot> shots;
  std::map<std::pair<int, int>, std::set<std::string>> seen;
  for (size_t i = 0; i < imgs.size(); ++i) {
    const JsonNode s = imgs.item(i);
    s.onlyKeys({"view", "slide", "exposures"});
    CaptureShot shot;
    const JsonNode v = s.at("view");
    if (v.size() != 2) v.error("must be [m, n]");
    shot.m = v.item(0).integer(0, c.geometry.Nu - 1);
    shot.n = v.item(1).integer(0, c.geometry.Nv - 1);
    shot.slide = s.at("slide").string();
    if (dual ? (shot.slide != "positive" && shot.slide != "negative") : shot.slide != "open")
      s.at("slide").error(
          dual ? fmt::format("must be positive or negative for the dual prefilter, got \"{}\"",
                             shot.slide)
               : fmt::format("must be open for the {} prefilter, got \"{}\"", toString(c.prefilter),
                             shot.slide));
    if (!seen[{shot.m, shot.n}].insert(shot.slide).second)
      s.error(fmt::format("view [{}, {}] has a second {} slide", shot.m, shot.n, shot.slide));
    const JsonNode ex = s.at("exposures");
    if (ex.size() < 1) ex.error("needs at least one exposure");
    if (c.response != ResponseMethod::Linear && ex.size() < 2)
      ex.error(fmt::format("needs at least 2 bracketed exposures for the {} response",
                           toString(c.response)));
    for (size_t k = 0; k < ex.size(); ++k)
      shot.exposures.push_back(readExposure(ex.item(k), c, defaults));
    shots.push_back(std::move(shot));
  }
  for (int n = 0; n < c.geometry.Nv; ++n)
    for (int m = 0; m < c.geometry.Nu; ++m)
      for (const std::string& want : slidesOfView(dual))
        if (!seen[{m, n}].count(want))
          fail("{}: images: view [{}, {}] has no {} slide (the grid is {} x {})", imgs.file(), m, n,
               want, c.geometry.Nu, c.geometry.Nv);
  return shots;
}

}  // namespace

std::string repeatedExposure(const std::vector<CaptureExposure>& bracket) {
  std::vector<const CaptureExposure*> order;
  for (const CaptureExposure& e : bracket) order.push_back(&e);
  std::sort(order.begin(), order.end(),
            [](auto* a, auto* b) { return a->relative() < b->relative(); });
  for (size_t i = 1; i < order.size(); ++i)
    if (order[i]->relative() / order[i - 1]->relative() < 1.01)
      return fmt::format(
          "the same exposure twice ({} s at f/{} ISO {}, relative {:.6g}, and {} s at f/{} ISO "
          "{}): a bracket "
          "needs distinct exposures",
          order[i - 1]->time, order[i - 1]->aperture, order[i - 1]->iso, order[i]->relative(),
          order[i]->time, order[i]->aperture, order[i]->iso);
  return "";
}

CaptureSpec readCapture(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail("{}: not a capture folder (no such directory)", dir.string());
  const fs::path file = dir / "capture.json";
  if (!fs::exists(file))
    fail("{}: missing (every capture folder has one, docs/CAPTURE.md)", file.string());
  const json j = parseJsonText(readTextFile(file), file.string());
  const std::string fname = file.string();
  const JsonNode root(j, fname);
  root.onlyKeys({"format", "version", "setup", "basis", "prefilter", "geometry", "slides", "camera",
                 "screen", "darkFrames", "images", "description", "simulated", "calibration"});
  CaptureSpec c;
  c.dir = dir;
  c.raw = j;
  if (root.at("format").string() != "luxfield-capture")
    root.at("format").error("must be \"luxfield-capture\"");
  if (root.at("version").integer(1, 1000) != 1) root.at("version").error("only version 1 is known");
  const std::string setup = root.at("setup").string();
  if (setup != "A" && setup != "B")
    root.at("setup").error(fmt::format("must be \"A\" or \"B\", got \"{}\"", setup));
  c.setup = setup == "A" ? Setup::A : Setup::B;
  if (root.has("basis")) c.basis = root.at("basis").string();
  if (root.has("prefilter")) {
    const std::string name = root.at("prefilter").string();
    c.prefilter = withContext(fname, [&] { return parsePrefilter(name); });
  }
  try {
    (void)makeBasisPair(c.basis);
  } catch (const Error& e) {
    fail("{}: {}", fname, e.what());
  }
  c.geometry = readGeometry(root.at("geometry"), c.basis);
  if (root.has("slides")) {
    const JsonNode s = root.at("slides");
    s.onlyKeys({"scalePositive", "scaleNegative", "dpi", "dualWidth", "ideal"});
    c.scalePositive = s.at("scalePositive").positive();
    c.scaleNegative = s.at("scaleNegative").positive();
    if (s.has("dpi")) c.slidesDpi = s.at("dpi").positive();
    if (s.has("dualWidth")) c.slidesDualWidth = s.at("dualWidth").length();
    if (s.has("ideal")) c.idealSlides = s.at("ideal").boolean();
  } else if (c.prefilter == Prefilter::Dual) {
    root.error(
        "slides: missing (the dual prefilter needs the slides' scale factors from `luxfield "
        "filters`)");
  }
  const ShotDefaults defaults = readCamera(root.at("camera"), c);
  if (c.setup == Setup::B) readScreen(root.at("screen"), c);
  if (root.has("darkFrames")) c.darks = readDarkFrames(root.at("darkFrames"), dir, defaults);
  c.shots = readShots(root.at("images"), c, defaults);
  return c;
}

void writeCaptureJson(const CaptureSpec& c) {
  writeTextFileAtomic(c.dir / "capture.json", c.raw.dump(1) + "\n");
}

}  // namespace luxfield
