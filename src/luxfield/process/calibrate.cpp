#include "luxfield/process/calibrate.h"

#include <algorithm>
#include <cmath>

#include "luxfield/capture/camera.h"
#include "luxfield/process/capture.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/math.h"

namespace luxfield {

using nlohmann::json;

namespace {

// A reference's irradiance: from starlight to a thousand suns, with room on both sides; the gain
// that comes from it stays far from overflow.
constexpr double kMinIrradiance = 1e-9, kMaxIrradiance = 1e9;

// The capture's per-shot defaults, for exposures that give none.
double cameraDefault(const CaptureSpec& c, const char* key) {
  const json& cam = c.raw.contains("camera") ? c.raw["camera"] : json::object();
  return cam.contains(key) && cam[key].is_number() ? cam[key].get<double>() : 0.0;
}

}  // namespace

namespace {

// The reference's light: its irradiance (one value or per channel), setup B's screen reflectance,
// the region of the image that sees it.
void readReferenceLight(const JsonNode& root, const CaptureSpec& capture, ReferenceSpec& r) {
  {
    const JsonNode e = root.at("irradiance");
    if (e.json().is_array()) {
      if (e.size() != 3) e.error("must be a number or [r, g, b] in W/m^2");
      for (size_t c = 0; c < 3; ++c)
        r.irradiance[c] = e.item(c).between(kMinIrradiance, kMaxIrradiance, " W/m^2");
    } else {
      r.irradiance.fill(e.between(kMinIrradiance, kMaxIrradiance, " W/m^2"));
    }
  }
  if (root.has("reflectance")) {
    if (capture.setup != Setup::B)
      root.at("reflectance")
          .error(
              "belongs to setup B (a screen); setup A's reference is an irradiance on the sensor");
    r.reflectance = root.at("reflectance").positive();
    if (r.reflectance > 1) root.at("reflectance").error("must be <= 1");
  }
  if (root.has("region")) {
    const JsonNode g = root.at("region");
    if (g.size() != 4) g.error("must be [x0, y0, x1, y1] in pixels");
    std::array<int, 4> box{};
    for (size_t i = 0; i < 4; ++i) box[i] = g.item(i).integer(0, 1 << 20);
    if (box[2] <= box[0] || box[3] <= box[1])
      g.error("must be [x0, y0, x1, y1] with x1 > x0 and y1 > y0");
    r.region = box;
  }
}

// The reference's dark frames and exposures, each file there, each exposure with a dark frame
// where the capture or the reference has any.
void readReferenceFrames(const JsonNode& root, const CaptureSpec& capture, const fs::path& dir,
                         ReferenceSpec& r) {
  const double aperture = cameraDefault(capture, "aperture"), iso = cameraDefault(capture, "iso");
  auto existing = [&](const JsonNode& n) {
    const fs::path rel = n.string();
    if (rel.empty()) n.error("empty file name");
    if (!fs::exists(dir / rel))
      n.error(fmt::format("image {} does not exist", (dir / rel).string()));
    return dir / rel;
  };
  if (root.has("darkFrames")) {
    const JsonNode d = root.at("darkFrames");
    for (size_t i = 0; i < d.size(); ++i) {
      const JsonNode f = d.item(i);
      f.onlyKeys({"file", "time", "iso"});
      CaptureDark dark{existing(f.at("file")), f.at("time").positive(),
                       f.has("iso") ? f.at("iso").positive() : iso};
      if (!(dark.iso > 0)) f.error("iso: missing (and no camera.iso in the capture)");
      r.darks.push_back(dark);
    }
  }
  const JsonNode ex = root.at("exposures");
  const bool linear = capture.response == ResponseMethod::Linear;
  if (ex.size() < (linear ? 1u : 2u))
    ex.error(linear ? "needs at least one exposure"
                    : fmt::format("needs a bracket of at least 2 exposures for the {} response",
                                  toString(capture.response)));
  for (size_t i = 0; i < ex.size(); ++i) {
    const JsonNode e = ex.item(i);
    e.onlyKeys({"file", "time", "aperture", "iso"});
    CaptureExposure x;
    x.file = existing(e.at("file"));
    x.time = e.at("time").positive();
    x.aperture = e.has("aperture") ? e.at("aperture").positive() : aperture;
    x.iso = e.has("iso") ? e.at("iso").positive() : iso;
    if (!(x.aperture > 0)) e.error("aperture: missing (and no camera.aperture in the capture)");
    if (!(x.iso > 0)) e.error("iso: missing (and no camera.iso in the capture)");
    // Dark frames: the reference's own, else the capture's; needed when either has any.
    const auto matches = [&](const CaptureDark& d) { return d.matches(x); };
    if ((!r.darks.empty() || !capture.darks.empty()) &&
        std::none_of(r.darks.begin(), r.darks.end(), matches) &&
        std::none_of(capture.darks.begin(), capture.darks.end(), matches))
      e.error(fmt::format(
          "no dark frame for time {} s at ISO {} (in the reference's darkFrames or the capture's)",
          x.time, x.iso));
    r.exposures.push_back(x);
  }
}

}  // namespace

ReferenceSpec readReference(const fs::path& path, const CaptureSpec& capture) {
  const fs::path file = fs::is_directory(path) ? path / "reference.json" : path;
  if (!fs::is_regular_file(file))
    fail("{}: missing (a reference folder holds reference.json, docs/CAPTURE.md)", file.string());
  const std::string name = file.string();
  const fs::path dir = fs::absolute(file).parent_path();
  ReferenceSpec r;
  r.file = file;
  r.raw = parseJsonText(readTextFile(file), name);
  const JsonNode root(r.raw, name);
  root.onlyKeys({"format", "version", "description", "setup", "irradiance", "reflectance", "region",
                 "exposures", "darkFrames", "simulated", "note"});
  if (root.at("format").string() != "luxfield-reference")
    root.at("format").error("must be \"luxfield-reference\"");
  if (root.at("version").integer(1, 1000) != 1) root.at("version").error("only version 1 is known");
  if (root.has("setup") && root.at("setup").string() != toString(capture.setup))
    root.at("setup").error(fmt::format("\"{}\", but the capture is setup {}",
                                       root.at("setup").string(), toString(capture.setup)));
  readReferenceLight(root, capture, r);
  readReferenceFrames(root, capture, dir, r);
  // The bracket's rules are the capture's (process/check.cpp): distinct exposures.
  if (const std::string repeated = repeatedExposure(r.exposures); !repeated.empty())
    root.at("exposures").error(repeated);
  return r;
}

namespace {

// The reference's bracket and its dark frames, read as the capture's are (same size and depth).
struct ReferenceBracket {
  std::vector<Shot> shots;
  std::vector<Image> darkImages;
  std::vector<const Image*> darks;
};

ReferenceBracket readReferenceBracket(const CaptureSpec& capture, const ReferenceSpec& ref,
                                      CaptureCamera& camera) {
  ReferenceBracket b;
  std::vector<Shot>& shots = b.shots;
  std::vector<Image>& darkImages = b.darkImages;
  std::vector<const Image*>& darks = b.darks;
  darkImages.reserve(ref.exposures.size());
  for (const CaptureExposure& x : ref.exposures) {
    shots.push_back({camera.load(x.file), x.relative()});
    const auto matches = [&](const CaptureDark& d) { return d.matches(x); };
    auto it = std::find_if(ref.darks.begin(), ref.darks.end(), matches);
    if (it != ref.darks.end()) {
      darkImages.push_back(camera.load(it->file));
    } else if (auto ct = std::find_if(capture.darks.begin(), capture.darks.end(), matches);
               ct != capture.darks.end()) {
      darkImages.push_back(camera.load(ct->file));
    } else {
      continue;  // readReference made sure none is needed
    }
    darks.push_back(&darkImages.back());
  }
  return b;
}

// The pixels that see the reference: its region, or the image's middle (A), or the screen
// window's footprint (B).
std::array<int, 4> referenceRegion(const CaptureSpec& capture, const ReferenceSpec& ref,
                                   const std::optional<ScreenMapping>& mapping, int W, int H) {
  const bool B = capture.setup == Setup::B;
  const LightFieldGeometry& g = capture.geometry;
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  std::array<int, 4> box{};
  if (ref.region) {
    box = *ref.region;
    if (box[2] > W || box[3] > H)
      fail("{}: region: [{}, {}, {}, {}] reaches outside the {} x {} images", ref.file.string(),
           box[0], box[1], box[2], box[3], W, H);
  } else if (!B) {
    box = {W / 10, H / 10, W - W / 10, H - H / 10};
  } else {
    // The window's footprint in the image.
    double x0 = W, y0 = H, x1 = 0, y1 = 0;
    for (Vec2 P : {Vec2{0, 0}, Vec2{Wm, 0}, Vec2{Wm, Hm}, Vec2{0, Hm}}) {
      const Vec2 p = mapping->toImage(P);
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x),
      y1 = std::max(y1, p.y);
    }
    box = {std::clamp(static_cast<int>(x0), 0, W), std::clamp(static_cast<int>(y0), 0, H),
           std::clamp(static_cast<int>(std::ceil(x1)), 0, W),
           std::clamp(static_cast<int>(std::ceil(y1)), 0, H)};
  }
  return box;
}

// Per channel, the mean of the middle 80 % of the pixels' gains (dust, hot pixels and the
// region's edge left out), checked finite, positive and within camera.gain's range.
void channelGains(std::array<std::vector<double>, 3>& gains, const ReferenceSpec& ref,
                  CalibrationResult& out) {
  for (size_t c = 0; c < 3; ++c) {
    std::vector<double>& v = gains[c];
    std::sort(v.begin(), v.end());
    const size_t cut = v.size() / 10;
    double sum = 0;
    for (size_t i = cut; i < v.size() - cut; ++i) sum += v[i];
    out.channelGain[c] = sum / static_cast<double>(v.size() - 2 * cut);
  }
  out.gain = (out.channelGain[0] + out.channelGain[1] + out.channelGain[2]) / 3;
  for (size_t c = 0; c < 3; ++c)
    if (!(std::isfinite(out.channelGain[c]) && out.channelGain[c] > 0))
      fail("{}: the gain of channel {} comes out {:g} from {} pixels: {}", ref.file.string(),
           "RGB"[c], out.channelGain[c], out.pixels,
           out.channelGain[c] <= 0
               ? "the dark frames are as bright as the exposures or brighter (are they of this "
                 "camera, "
                 "with the shutter closed?)"
               : "the irradiance and the images disagree by more than a number can hold");
  if (!(out.gain >= kMinGain && out.gain <= kMaxGain))
    fail(
        "{}: the gain comes out {:g}, outside camera.gain's {:g} .. {:g} (is the irradiance in "
        "W/m^2?)",
        ref.file.string(), out.gain, kMinGain, kMaxGain);
}

}  // namespace

namespace {

// Per channel, every pixel's gain (the merged value over the reference's irradiance, and for setup
// B the screen's radiance and the lens's cos^4) where the bracket exposes it well in every
// channel; setup B without a region: inside the window, 5 % from its edges.
std::array<std::vector<double>, 3> pixelGains(const CaptureSpec& capture, const ReferenceSpec& ref,
                                              const std::vector<Shot>& shots, const Image& hdr,
                                              const std::optional<ScreenMapping>& mapping,
                                              const std::array<int, 4>& box, double reflectance) {
  const bool B = capture.setup == Setup::B;
  const LightFieldGeometry& g = capture.geometry;
  const double Wm = g.W * g.ds, Hm = g.H * g.dt;
  size_t shortest = 0, longest = 0;
  for (size_t j = 0; j < shots.size(); ++j) {
    if (shots[j].exposure < shots[shortest].exposure) shortest = j;
    if (shots[j].exposure > shots[longest].exposure) longest = j;
  }
  std::array<std::vector<double>, 3> gains;
  for (int y = box[1]; y < box[3]; ++y)
    for (int x = box[0]; x < box[2]; ++x) {
      const Vec2 pixel{x + 0.5, y + 0.5};
      double factor = 1;  // the merged value per unit gain and irradiance
      if (B) {
        if (!ref.region) {  // inside the window, 5 % from its edges
          const Vec2 S = mapping->toScreen(pixel);
          if (!(S.x > 0.05 * Wm && S.x < 0.95 * Wm && S.y > 0.05 * Hm && S.y < 0.95 * Hm)) continue;
        }
        factor = reflectance / kPi * Intrinsics::cos4(capture.intrinsics.undistort(pixel));
      }
      bool good = true;  // a well-exposed sample in every channel
      for (int c = 0; c < 3; ++c) {
        const Image& s = shots[shortest].codes;
        const Image& l = shots[longest].codes;
        const int ch = s.channels() == 1 ? 0 : c;
        good =
            good && s.at(x, y, ch) < capture.saturation && l.at(x, y, ch) > capture.underexposure;
      }
      if (!good) continue;
      for (int c = 0; c < 3; ++c)
        gains[static_cast<size_t>(c)].push_back(hdr.at(x, y, c) /
                                                (ref.irradiance[static_cast<size_t>(c)] * factor));
    }
  return gains;
}

}  // namespace

CalibrationResult calibrateCapture(const CaptureSpec& capture, const ReferenceSpec& ref) {
  CalibrationResult out;
  const bool linear = capture.response == ResponseMethod::Linear;
  const bool B = capture.setup == Setup::B;
  CaptureCamera camera(capture);
  ReferenceBracket bracket = readReferenceBracket(capture, ref, camera);
  std::vector<Shot>& shots = bracket.shots;
  // The response: for 8-bit images recovered from the capture's brackets and this one together.
  std::vector<std::vector<Shot>> extra;
  if (!linear && capture.responseCurve.empty()) extra.push_back(shots);
  out.response = camera.response(extra, out.notes);
  const MergeOptions mo{.underexposed = capture.underexposure,
                        .saturated = capture.saturation,
                        .linearInputs = linear};
  const Image hdr = mergeHdr(shots, out.response, bracket.darks, mo);
  const int W = hdr.width(), H = hdr.height();

  // The pixels that see the reference.
  std::optional<ScreenMapping> mapping;
  if (B) mapping = fitScreenMapping(capture.intrinsics, capture.imagePoints, capture.screenPoints);
  const std::array<int, 4> box = referenceRegion(capture, ref, mapping, W, H);
  out.region = box;
  out.reflectance = B ? (ref.reflectance > 0 ? ref.reflectance : capture.albedo) : 0;
  std::array<std::vector<double>, 3> gains =
      pixelGains(capture, ref, shots, hdr, mapping, box, out.reflectance);
  out.pixels = gains[1].size();
  if (out.pixels < 16)
    fail(
        "{}: only {} well-exposed pixels in the region [{}, {}, {}, {}] (saturated or too dark in "
        "every exposure?)",
        ref.file.string(), out.pixels, box[0], box[1], box[2], box[3]);
  channelGains(gains, ref, out);
  double var = 0;
  for (double v : gains[1]) var += (v - out.channelGain[1]) * (v - out.channelGain[1]);
  out.spread = std::sqrt(var / static_cast<double>(gains[1].size())) / out.channelGain[1];
  out.notes.push_back(
      fmt::format("gain {:.6g} from {} pixels of [{}, {}, {}, {}] (channels {:.6g} {:.6g} {:.6g}, "
                  "pixel spread {:.2f} %)",
                  out.gain, out.pixels, box[0], box[1], box[2], box[3], out.channelGain[0],
                  out.channelGain[1], out.channelGain[2], 100 * out.spread));
  return out;
}

void writeCalibratedCapture(const CaptureSpec& capture, const ReferenceSpec& ref,
                            const CalibrationResult& r, const fs::path& out) {
  const fs::path absOut = fs::absolute(out).lexically_normal();
  const fs::path absCapture = fs::absolute(capture.dir).lexically_normal();
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out)))
    failParameter("out", "{} exists and is not an empty folder (nothing is overwritten)",
                  out.string());
  if (absOut == absCapture || fs::weakly_canonical(out) == fs::weakly_canonical(capture.dir))
    failParameter("out",
                  "{} is the capture folder: the calibrated capture.json goes into a new folder",
                  out.string());
  // Every file named relative to the new folder, pointing at the original.
  const auto moved = [&](const json& file) {
    const fs::path abs = (absCapture / file.get<std::string>()).lexically_normal();
    return abs.lexically_relative(absOut).generic_string();
  };
  json j = capture.raw;
  for (json& shot : j["images"])
    for (json& e : shot["exposures"]) e["file"] = moved(e["file"]);
  if (j.contains("darkFrames"))
    for (json& d : j["darkFrames"]) d["file"] = moved(d["file"]);
  json& cam = j["camera"];
  const double previous = cam.contains("gain") ? cam["gain"].get<double>() : 0.0;
  cam["gain"] = r.gain;
  const bool curve = !r.response.linear.empty();
  if (curve) cam["responseCurve"] = "response.json";
  json record = {
      {"reference",
       fs::absolute(ref.file).lexically_normal().lexically_relative(absOut).generic_string()},
      {"irradiance", ref.irradiance},
      {"region", r.region},
      {"pixels", r.pixels},
      {"gain", r.gain},
      {"channelGain", r.channelGain},
      {"pixelSpread", r.spread},
      {"notes", r.notes},
      {"from", absCapture.generic_string()}};
  if (capture.setup == Setup::B) record["reflectance"] = r.reflectance;
  if (previous > 0) record["previousGain"] = previous;
  j["calibration"] = record;
  const bool created = !fs::exists(out);
  fs::create_directories(out);
  try {
    if (curve) {
      json rj = responseToJson(r.response);
      rj["note"] = fmt::format(
          "recovered by luxfield calibrate from {} and {}; anchored at the black level {}",
          capture.dir.string(), ref.file.string(), capture.blackLevel);
      writeTextFileAtomic(out / "response.json", rj.dump(1) + "\n");
    }
    writeTextFileAtomic(out / "capture.json", j.dump(1) + "\n");
  } catch (...) {
    std::error_code ec;
    fs::remove(out / "response.json", ec);
    if (created) fs::remove(out, ec);
    throw;
  }
}

}  // namespace luxfield
