#include "luxfield/process/capture.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>

#include "luxfield/basis/dual.h"
#include "luxfield/capture/camera.h"
#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/hash.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield {

using nlohmann::json;

// ---- Processing ------------------------------------------------------------------------------

namespace {

// Camera images as the merge wants them: 8-bit codes (0..255) for a nonlinear response, raw
// values for linear inputs. Problems name the file.
Image loadCameraImage(const fs::path& path, bool linear, int& width, int& height, int& depth,
                      std::mutex& sizeMutex) {
  const std::string ext = lowerExtension(path);
  // The size from the header first: an image of another size (or a huge one) is refused before
  // anything is decoded.
  const ImageHeader header = readImageHeader(path);
  {
    std::lock_guard lock(sizeMutex);
    if (width != 0 && (header.width != width || header.height != height))
      fail("{}: {}x{} pixels, but the other images of this capture are {}x{}", path.string(),
           header.width, header.height, width, height);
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
    fail(
        "{}: {}-bit image, but the response is recovered from 8-bit images (use camera.response "
        "\"linear\" for "
        "linear 16-bit or float inputs)",
        path.string(), bits == 32 ? 32 : bits);
  if (!linear)
    for (float& v : img.data()) v = std::round(v * 255.0f);
  {
    std::lock_guard lock(sizeMutex);
    if (width == 0) {
      width = img.width();
      height = img.height();
      depth = bits;
    } else if (img.width() != width || img.height() != height) {
      fail("{}: {}x{} pixels, but the other images of this capture are {}x{}", path.string(),
           img.width(), img.height(), width, height);
    } else if (bits != depth) {
      // The black level is a code of one bit depth.
      fail("{}: a {}-bit image, but the other images of this capture are {}-bit", path.string(),
           bits, depth);
    }
  }
  return img;
}

// The raw value (as loaded, full scale 1) of an integer code of a linear image of this depth.
double rawOfCode(double code, int bits) {
  return bits >= 32 ? code : code / (std::ldexp(1.0, bits) - 1);
}

// Box-filter resampling weights of n input cells onto m output cells covering the same extent:
// each output cell averages the input cells it overlaps, weighted by the overlap.
struct BoxWeights {
  std::vector<std::vector<std::pair<int, double>>> w;
  BoxWeights(int in, int out) : w(static_cast<size_t>(out)) {
    const double r = static_cast<double>(in) / out;
    for (int o = 0; o < out; ++o) {
      const double a = o * r, b = (o + 1) * r;
      for (int i = static_cast<int>(std::floor(a));
           i < std::min(in, static_cast<int>(std::ceil(b))); ++i) {
        const double ov = std::min(b, i + 1.0) - std::max(a, static_cast<double>(i));
        if (ov > 1e-12) w[static_cast<size_t>(o)].push_back({i, ov / r});
      }
    }
  }
};

}  // namespace

namespace {

// The steps of processCapture.

// The output geometry: capture.json's, at another resolution or with the pitch snapped where
// asked, with the window shift of every view.
LightFieldGeometry outputGeometry(const CaptureSpec& spec, const ProcessOptions& opt,
                                  ProcessReport& rep) {
  LightFieldGeometry g = spec.geometry;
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
    if (spec.setup != Setup::B)
      failParameter("snap pitch", "only Setup B's screen can be resampled at another pitch");
    for (const std::string& note : snapPitchToGridStep(g, SnapKeeps::Window))
      rep.notes.push_back("snap pitch: " + note);
  }
  try {
    setMovingWindow(g);
    g.validate();
  } catch (const Error& e) {
    fail("{}: {}", (spec.dir / "capture.json").string(), e.what());
  }
  return g;
}

}  // namespace

namespace detail {

// The capture's camera images, all of one size and bit depth: the dark frames loaded once,
// every shot's bracket on demand.
class CameraImages {
 public:
  CameraImages(const CaptureSpec& spec, bool linear) : spec_(spec), linear_(linear) {
    darks_.resize(spec.darks.size());
    parallelFor(0, static_cast<int64_t>(spec.darks.size()), [&](int64_t i) {
      darks_[static_cast<size_t>(i)] = load(spec.darks[static_cast<size_t>(i)].file);
    });
  }
  void bracket(const CaptureShot& shot, std::vector<Shot>& shots,
               std::vector<const Image*>& darks) {
    for (const CaptureExposure& x : shot.exposures) {
      shots.push_back({load(x.file), x.relative()});
      if (!spec_.darks.empty()) darks.push_back(darkFor(x));
    }
  }
  int width() const { return width_; }
  int height() const { return height_; }
  // The images' bit depth (32: float), from the first image loaded (loading one if none was).
  int bitDepth() {
    if (width_ == 0) (void)load(spec_.shots.front().exposures.front().file);
    return depth_;
  }
  // Any photograph of this camera (relative to the capture folder, or absolute).
  Image load(const fs::path& file) {
    return loadCameraImage(spec_.dir / file, linear_, width_, height_, depth_, sizeMutex_);
  }

 private:
  const Image* darkFor(const CaptureExposure& x) const {
    for (size_t i = 0; i < spec_.darks.size(); ++i)
      if (spec_.darks[i].matches(x)) return &darks_[i];
    return nullptr;
  }
  const CaptureSpec& spec_;
  bool linear_;
  int width_ = 0, height_ = 0, depth_ = 0;
  std::mutex sizeMutex_;
  std::vector<Image> darks_;
};

}  // namespace detail

using detail::CameraImages;

namespace {

ResponseCurve recoverFromBrackets(const CaptureSpec& spec, ResponseMethod method,
                                  CameraImages& images, const std::vector<std::vector<Shot>>& extra,
                                  std::string& note);

// camera.responseCurve's file, its errors under that key.
ResponseCurve readCaptureResponse(const CaptureSpec& spec) {
  return withContext((spec.dir / "capture.json").string() + ": camera.responseCurve",
                     [&] { return readResponseFile(spec.dir / spec.responseCurve); });
}

// The camera's response, anchored at the black level (the linear value is 0 for no light):
// given (the options, or camera.responseCurve), or recovered from pixels of up to 24 brackets
// spread over the capture (views differ in brightness, so together they cover the codes better
// than any one) and `extra` brackets; linear inputs only subtract the black level.
ResponseCurve captureResponse(const CaptureSpec& spec, const ProcessOptions& opt,
                              ResponseMethod method, CameraImages& images,
                              const std::vector<std::vector<Shot>>& extra,
                              std::vector<std::string>& notes) {
  ResponseCurve curve;
  if (method == ResponseMethod::Linear) {
    notes.push_back("response: linear inputs, no response recovery");
    if (spec.blackLevel > 0) anchorAtBlack(curve, rawOfCode(spec.blackLevel, images.bitDepth()));
  } else {
    if (opt.knownResponse) {
      curve = *opt.knownResponse;
      notes.push_back(fmt::format("response: the given {} curve", curve.method));
    } else if (!spec.responseCurve.empty()) {
      // The curve a gain was calibrated with (luxfield calibrate): recovering another one would
      // move the unit the gain refers to by about 1 %.
      curve = readCaptureResponse(spec);
      notes.push_back(fmt::format("response: the {} curve of {} (camera.responseCurve)",
                                  curve.method, spec.responseCurve.string()));
    } else {
      std::string note;
      curve = recoverFromBrackets(spec, method, images, extra, note);
      notes.push_back(note);
    }
    withContext((spec.dir / "capture.json").string(),
                [&] { anchorAtBlack(curve, spec.blackLevel); });
  }
  if (spec.blackLevel > 0)
    notes.push_back(fmt::format("black level: code {} is no light", spec.blackLevel));
  return curve;
}

// Pixels of up to 24 of the capture's brackets, in bracket order, and `extra` brackets after
// them (calibrate's reference), into one curve.
ResponseCurve recoverFromBrackets(const CaptureSpec& spec, ResponseMethod method,
                                  CameraImages& images, const std::vector<std::vector<Shot>>& extra,
                                  std::string& note) {
  const size_t count = std::min<size_t>(24, spec.shots.size());
  ResponseSamples data;
  std::vector<ResponseSamples> perShot(
      count);  // gathered in bracket order: the same curve every run
  const bool debevec = method == ResponseMethod::Debevec;
  const int perBracket = debevec ? std::max(16, 400 / static_cast<int>(count))
                                 : std::max(200, 40000 / static_cast<int>(count));
  parallelFor(0, static_cast<int64_t>(count), [&](int64_t b) {
    const CaptureShot& shot = spec.shots[static_cast<size_t>(b) * spec.shots.size() / count];
    std::vector<Shot> shots;
    std::vector<const Image*> darks;
    images.bracket(shot, shots, darks);
    ResponseSamples local;
    try {
      local.add(shots, perBracket, debevec, static_cast<uint64_t>(b) + 1);
    } catch (const Error& e) {
      fail("{}: {}", (spec.dir / shot.exposures.front().file).string(), e.what());
    }
    perShot[static_cast<size_t>(b)] = std::move(local);
  });
  for (ResponseSamples& local : perShot) {
    for (int c = 0; c < 3; ++c)
      for (auto& s : local.series[static_cast<size_t>(c)])
        data.series[static_cast<size_t>(c)].push_back(std::move(s));
    ++data.brackets;
  }
  for (size_t b = 0; b < extra.size(); ++b) data.add(extra[b], perBracket, debevec, count + b + 1);
  const ResponseOptions ro{.smoothness = spec.smoothness};
  ResponseCurve response;
  try {
    response = debevec ? recoverResponseDebevec(data, ro) : recoverResponseRobertson(data, ro);
  } catch (const Error& e) {
    fail("{}: {}", (spec.dir / "capture.json").string(), e.what());
  }
  note = fmt::format("response: {} from {} pixels of {} brackets", toString(method),
                     data.series[1].size(), data.brackets);
  return response;
}

// Setup B: per output sample (S x S per pixel), its position in the camera image and the factor
// that turns the merged value there into irradiance on M.
struct ScreenSamples {
  struct Sample {
    Vec2 pixel;
    double factor;  // E = factor * merged value
  };
  int S = 1;
  std::vector<Sample> samples;  // [pixel][b][a]
};

ScreenSamples screenSamples(const CaptureSpec& spec, const LightFieldGeometry& g,
                            const ProcessOptions& opt, double gain, int camW, int camH,
                            ProcessReport& rep) {
  withContext((spec.dir / "capture.json").string() + ": camera.intrinsics",
              [&] { spec.intrinsics.checkInvertible(camW, camH); });
  const ScreenMapping mapping =
      fitScreenMapping(spec.intrinsics, spec.imagePoints, spec.screenPoints);
  rep.homographyRmsPixels = mapping.rmsResidual;
  rep.notes.push_back(
      fmt::format("rectification: homography from {} reference points, RMS residual {:.3f} px",
                  spec.imagePoints.size(), mapping.rmsResidual));
  const Vec2 c{0.5 * g.W * g.ds, 0.5 * g.H * g.dt};
  const Vec2 p0 = mapping.toImage(c);
  const Vec2 ps = mapping.toImage(c + Vec2{g.ds, 0}) - p0,
             pt = mapping.toImage(c + Vec2{0, g.dt}) - p0;
  const double span = std::max(std::hypot(ps.x, ps.y), std::hypot(pt.x, pt.y));
  ScreenSamples out;
  const int S = out.S =
      opt.supersample > 0 ? opt.supersample : std::clamp(static_cast<int>(std::ceil(span)), 1, 16);
  rep.notes.push_back(fmt::format(
      "rectification: {} x {} samples per output pixel ({:.1f} camera pixels across one)", S, S,
      span));
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  out.samples.resize(W * H * static_cast<size_t>(S * S));
  size_t outside = 0;
  for (size_t j = 0; j < H; ++j)
    for (size_t k = 0; k < W; ++k)
      for (int b = 0; b < S; ++b)
        for (int a = 0; a < S; ++a) {
          const Vec2 X{(static_cast<double>(k) + (a + 0.5) / S) * g.ds,
                       (static_cast<double>(j) + (b + 0.5) / S) * g.dt};
          const Vec2 n = mapping.normalised(X);
          ScreenSamples::Sample& s =
              out.samples[((j * W + k) * static_cast<size_t>(S) + static_cast<size_t>(b)) *
                              static_cast<size_t>(S) +
                          static_cast<size_t>(a)];
          s.pixel = mapping.intrinsics.distort(n);
          // value = gain * L * cos^4, L = albedo E / pi.
          s.factor = kPi / (spec.albedo * gain * Intrinsics::cos4(n) * S * S);
          if (s.pixel.x < 0 || s.pixel.y < 0 || s.pixel.x > camW || s.pixel.y > camH) ++outside;
        }
  if (outside > 0)
    fail(
        "{}: {} of the window's samples fall outside the {}x{} camera image: check "
        "screenCorners/referencePoints "
        "and the intrinsics",
        (spec.dir / "capture.json").string(), outside, camW, camH);
  return out;
}

// One merged camera image as irradiance on M's window, [row from the bottom][col][rgb].
std::vector<double> windowIrradiance(const Image& hdr, const LightFieldGeometry& g,
                                     const ScreenSamples* screen, double gain) {
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  std::vector<double> E(W * H * 3, 0.0);
  if (screen) {
    const size_t SS = static_cast<size_t>(screen->S * screen->S);
    for (size_t p = 0; p < W * H; ++p)
      for (size_t q = 0; q < SS; ++q) {
        const ScreenSamples::Sample& s = screen->samples[p * SS + q];
        float val[3] = {0, 0, 0};
        sampleBilinear(hdr, s.pixel, val);
        for (int c = 0; c < 3; ++c) E[p * 3 + static_cast<size_t>(c)] += s.factor * val[c];
      }
    return E;
  }
  // Setup A: the sensor is M; image row 0 is the window's top row.
  const BoxWeights wx(hdr.width(), g.W), wy(hdr.height(), g.H);
  for (size_t j = 0; j < H; ++j)
    for (size_t k = 0; k < W; ++k)
      for (const auto& [y, ay] : wy.w[H - 1 - j])
        for (const auto& [x, ax] : wx.w[k])
          for (int c = 0; c < 3; ++c)
            E[(j * W + k) * 3 + static_cast<size_t>(c)] +=
                ay * ax * hdr.at(x, y, hdr.channels() == 1 ? 0 : c) / gain;
  return E;
}

// The light field's metadata: what it was processed from and how.
LightFieldInfo processedInfo(const CaptureSpec& spec, const ProcessOptions& opt,
                             ResponseMethod method, const ProcessReport& rep) {
  LightFieldInfo info;
  info.basis = spec.basis;
  info.dualSpec = makeBasisPair(spec.basis).dual.spec;
  info.prefilter = spec.prefilter;
  info.unit = spec.gain > 0 ? "W/m^2" : "relative";
  info.description = fmt::format("processed from the capture folder {} (setup {})",
                                 spec.dir.filename().string(), toString(spec.setup));
  info.provenance = {{"capture", spec.dir.string()},
                     {"processing",
                      {{"response", toString(method)},
                       {"median5x5", opt.median5x5},
                       {"images", rep.images},
                       {"darkFrames", rep.darkFrames},
                       {"homographyRmsPixels", rep.homographyRmsPixels},
                       {"notes", rep.notes}}}};
  if (spec.raw.contains("simulated")) info.provenance["simulated"] = spec.raw["simulated"];
  return info;
}

// ---- the work folder (resumable processing) ---------------------------------------------------

constexpr char kPartMagic[8] = {'L', 'X', 'F', 'P', 'A', 'R', 'T', '1'};

// What one view-and-slide part depends on: capture.json, the options that change its values, the
// response, and its own images (size and modification time).
uint64_t partKey(const CaptureSpec& spec, const ProcessOptions& opt, const LightFieldGeometry& g,
                 const ResponseCurve& response, const CaptureShot& shot) {
  uint64_t h = 0xcbf29ce484222325ull;
  const std::string text = spec.raw.dump();
  h = hashBytes(text.data(), text.size(), h);
  const std::string options =
      fmt::format("{} {} {} {} {} {}x{} {}", opt.median5x5, opt.supersample, opt.snapPitch,
                  static_cast<int>(opt.weighting), g.W, g.H, g.ds, g.dt);
  h = hashBytes(options.data(), options.size(), h);
  h = hashBytes(response.linear.data(), response.linear.size() * sizeof(response.linear[0]), h);
  h = hashBytes(response.method.data(), response.method.size(), h);
  h = hashBytes(&response.black, sizeof response.black, h);
  for (const CaptureExposure& x : shot.exposures) {
    std::error_code ec;
    const auto size = fs::file_size(spec.dir / x.file, ec);
    const auto time = fs::last_write_time(spec.dir / x.file, ec).time_since_epoch().count();
    const std::string f = fmt::format("{} {} {}", x.file.string(), size, time);
    h = hashBytes(f.data(), f.size(), h);
  }
  return h;
}

fs::path partPath(const fs::path& dir, const CaptureShot& shot) {
  return dir / fmt::format("view_{:04d}_{:04d}_{}.part", shot.m, shot.n, shot.slide);
}

// A part written before, if it is complete, of this key and size, and its checksum matches.
// The merge's counts travel with the part, so a resumed run reports what an uninterrupted one does.
struct PartStats {
  uint64_t saturated = 0, underexposed = 0, pixels = 0;
};

bool loadPart(const fs::path& path, uint64_t key, size_t n, std::vector<double>& out,
              PartStats& stats) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char magic[8];
  uint64_t k = 0, count = 0, sum = 0;
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(&k), sizeof k);
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  in.read(reinterpret_cast<char*>(&stats), sizeof stats);
  if (!in || std::memcmp(magic, kPartMagic, sizeof magic) != 0 || k != key || count != n)
    return false;
  out.resize(n);
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n * sizeof(double)));
  in.read(reinterpret_cast<char*>(&sum), sizeof sum);
  if (!in || in.peek() != std::char_traits<char>::eof()) return false;
  return sum == hashBytes(out.data(), n * sizeof(double), hashBytes(&stats, sizeof stats, key));
}

void savePart(const fs::path& path, uint64_t key, const std::vector<double>& v,
              const PartStats& stats) {
  AtomicOutput output(path);
  {
    std::ofstream o(output.tempPath(), std::ios::binary);
    const uint64_t count = v.size(), sum = hashBytes(v.data(), v.size() * sizeof(double),
                                                     hashBytes(&stats, sizeof stats, key));
    o.write(kPartMagic, sizeof kPartMagic);
    o.write(reinterpret_cast<const char*>(&key), sizeof key);
    o.write(reinterpret_cast<const char*>(&count), sizeof count);
    o.write(reinterpret_cast<const char*>(&stats), sizeof stats);
    o.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(v.size() * sizeof(double)));
    o.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    if (!o) fail("{}: write failed", path.string());
  }
  output.commit();
}

}  // namespace

CaptureCamera::CaptureCamera(const CaptureSpec& spec)
    : spec_(spec),
      images_(std::make_unique<CameraImages>(spec, spec.response == ResponseMethod::Linear)) {}
CaptureCamera::~CaptureCamera() = default;
Image CaptureCamera::load(const fs::path& path) { return images_->load(path); }
ResponseCurve CaptureCamera::response(const std::vector<std::vector<Shot>>& extra,
                                      std::vector<std::string>& notes) {
  return captureResponse(spec_, {}, spec_.response, *images_, extra, notes);
}
int CaptureCamera::bitDepth() { return images_->bitDepth(); }

namespace {

ResponseMethod responseMethodFor(const CaptureSpec& spec, const ProcessOptions& opt) {
  const ResponseMethod responseMethod = opt.response.value_or(spec.response);
  const bool linear = responseMethod == ResponseMethod::Linear;
  if (linear != (spec.response == ResponseMethod::Linear))
    failParameter("response", "{}: {}'s images are {}", toString(responseMethod),
                  (spec.dir / "capture.json").string(),
                  spec.response == ResponseMethod::Linear
                      ? "linear (no response to recover)"
                      : "nonlinear (their response must be recovered)");
  return responseMethod;
}

}  // namespace

namespace {

// The views in memory and every worker's bracket, against this machine's memory: a geometry that
// cannot fit is refused before anything is loaded, naming the keys.
void checkProcessingMemory(const CaptureSpec& spec, const LightFieldGeometry& g, int cameraWidth,
                           int cameraHeight) {
  size_t bracket = 0;
  for (const CaptureShot& s : spec.shots) bracket = std::max(bracket, s.exposures.size());
  const double pixels = static_cast<double>(cameraWidth) * cameraHeight;
  const double views = static_cast<double>(g.viewCount()) * g.W * g.H * 3 * 4;
  const double bytes =
      views + std::max(1, threadCount()) * (static_cast<double>(bracket) + 2) * pixels * 3 * 4 +
      static_cast<double>(spec.darks.size()) * pixels * 3 * 4;
  const double memory = physicalMemoryBytes();
  if (memory > 0 && bytes > 0.8 * memory)
    fail(
        "{}: geometry: {} x {} views of {} x {} pixels from {} x {} camera images need about "
        "{:.1f} GB, more than this "
        "machine's {:.1f} GB allow",
        (spec.dir / "capture.json").string(), g.Nu, g.Nv, g.W, g.H, cameraWidth, cameraHeight,
        bytes / 1e9, memory / 1e9);
}

}  // namespace

void preflightCapture(const CaptureSpec& spec, const ProcessOptions& opt, int cameraWidth,
                      int cameraHeight) {
  ProcessReport rep;
  const ResponseMethod method = responseMethodFor(spec, opt);
  const LightFieldGeometry g = outputGeometry(spec, opt, rep);
  checkProcessingMemory(spec, g, cameraWidth, cameraHeight);
  if (method != ResponseMethod::Linear && !opt.knownResponse && !spec.responseCurve.empty()) {
    ResponseCurve curve = readCaptureResponse(spec);
    withContext((spec.dir / "capture.json").string(),
                [&] { anchorAtBlack(curve, spec.blackLevel); });
  }
  if (spec.setup == Setup::B)
    (void)screenSamples(spec, g, opt, spec.gain > 0 ? spec.gain : 1, cameraWidth, cameraHeight,
                        rep);
}

namespace {

// One view and slide's irradiance on the output window: from the work folder when resuming and its
// part is there, else merged, corrected and resampled (and kept there). Not complete when another
// index threw meanwhile (an error, Ctrl-C): the nested loops of this one may have stopped early.
struct ShotResult {
  std::vector<double> E;
  PartStats stats;
  bool resumed = false, complete = true;
};

ShotResult processShot(const CaptureSpec& spec, const ProcessOptions& opt,
                       const LightFieldGeometry& g, const ResponseCurve& response,
                       CameraImages& images, const MergeOptions& mo, const ScreenSamples* screen,
                       double gain, const CaptureShot& shot) {
  ShotResult r;
  const size_t values = static_cast<size_t>(g.W) * static_cast<size_t>(g.H) * 3;
  const uint64_t key = opt.workDir ? partKey(spec, opt, g, response, shot) : 0;
  if (opt.workDir && opt.resume &&
      loadPart(partPath(*opt.workDir, shot), key, values, r.E, r.stats)) {
    r.resumed = true;
    return r;
  }
  std::vector<Shot> shots;
  std::vector<const Image*> darks;
  images.bracket(shot, shots, darks);
  MergeStats ms;
  Image hdr = mergeHdr(shots, response, darks, mo, &ms);
  shots.clear();
  if (opt.median5x5) hdr = median5x5(hdr);
  r.E = windowIrradiance(hdr, g, screen, gain);
  r.stats = {ms.saturatedEverywhere, ms.underexposedEverywhere, ms.pixels};
  if (parallelCancelled()) {
    r.complete = false;
    return r;
  }
  if (opt.workDir) savePart(partPath(*opt.workDir, shot), key, r.E, r.stats);
  return r;
}

// What processing used and rejected, for the report's notes.
void addProcessNotes(ProcessReport& rep, const ImageHeader& camera, const LightFieldGeometry& g) {
  rep.notes.push_back(
      fmt::format("{} views from {} images and {} dark frames; camera {}x{} -> {}x{} per view",
                  rep.views, rep.images, rep.darkFrames, camera.width, camera.height, g.W, g.H));
  rep.notes.push_back(fmt::format(
      "rejected: {} pixels saturated in every exposure (lower bounds kept), {} too dark in "
      "every exposure, of {}",
      rep.saturatedEverywhere, rep.underexposedEverywhere, rep.pixels));
}

}  // namespace

LightField processCapture(const CaptureSpec& spec, const ProcessOptions& opt,
                          ProcessReport* report) {
  const auto start = std::chrono::steady_clock::now();
  ProcessReport rep;
  const ResponseMethod responseMethod = responseMethodFor(spec, opt);
  const bool linear = responseMethod == ResponseMethod::Linear;
  const LightFieldGeometry g = outputGeometry(spec, opt, rep);
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);

  CameraImages images(spec, linear);
  rep.darkFrames = static_cast<int>(spec.darks.size());
  if (spec.darks.empty()) rep.notes.push_back("no dark frames: dark current is not subtracted");

  // 1. The response.
  const ResponseCurve response = captureResponse(spec, opt, responseMethod, images, {}, rep.notes);
  rep.response = toString(responseMethod);
  const MergeOptions mo{.underexposed = spec.underexposure,
                        .saturated = spec.saturation,
                        .linearInputs = linear,
                        .weighting = opt.weighting};
  const double gain = spec.gain > 0 ? spec.gain : 1;
  if (spec.gain <= 0) rep.notes.push_back("no camera.gain: the light field is in relative units");

  // 2. Setup B's samples, for the camera's size (from the first image's header: every image is
  //    checked against it as it is loaded).
  const ImageHeader camera = readImageHeader(spec.dir / spec.shots.front().exposures.front().file);
  checkProcessingMemory(spec, g, camera.width, camera.height);
  ScreenSamples screen;
  if (spec.setup == Setup::B)
    screen = screenSamples(spec, g, opt, gain, camera.width, camera.height, rep);

  // 3. Every view: merge, correct, resample; E = sP E+ - sN E-.
  std::vector<float> views(g.viewCount() * W * H * 3, 0.0f);
  std::atomic<size_t> sat{0}, under{0}, pixels{0};
  std::atomic<int> imageCount{0};
  std::mutex accumulate;
  Progress progress("process", static_cast<int64_t>(spec.shots.size()));
  const bool dual = spec.prefilter == Prefilter::Dual;
  if (opt.workDir) fs::create_directories(*opt.workDir);
  std::atomic<int> resumed{0}, processedNow{0};
  std::atomic<bool> stopping{false};
  parallelFor(0, static_cast<int64_t>(spec.shots.size()), [&](int64_t si) {
    const CaptureShot& shot = spec.shots[static_cast<size_t>(si)];
    if (stopping) return;  // --stop-after reached: the rest waits for --resume
    const ShotResult r = processShot(spec, opt, g, response, images, mo,
                                     spec.setup == Setup::B ? &screen : nullptr, gain, shot);
    if (!r.complete) return;
    imageCount += static_cast<int>(shot.exposures.size());
    resumed += r.resumed;
    sat += r.stats.saturated;
    under += r.stats.underexposed;
    pixels += r.stats.pixels;
    if (!r.resumed && opt.stopAfter > 0 && ++processedNow >= opt.stopAfter) stopping = true;
    const std::vector<double>& E = r.E;
    const double sign = !dual                      ? 1.0
                        : shot.slide == "positive" ? spec.scalePositive
                                                   : -spec.scaleNegative;
    const size_t v =
        static_cast<size_t>(shot.n) * static_cast<size_t>(g.Nu) + static_cast<size_t>(shot.m);
    float* out = &views[v * W * H * 3];
    {
      std::lock_guard lock(accumulate);
      for (size_t i = 0; i < W * H * 3; ++i) out[i] += static_cast<float>(sign * E[i]);
    }
    progress.advance();
  });
  progress.done();
  if (stopping) throw Interrupted();
  // Finite in, finite out: a float EXR of 1e38 over a small gain overflows.
  if (const auto bad =
          std::find_if(views.begin(), views.end(), [](float v) { return !std::isfinite(v); });
      bad != views.end())
    fail(
        "{}: the light field's values overflow a float ({} at sample {}): the images' values over "
        "camera.gain {:g} are "
        "beyond 3.4e38 W/m^2",
        (spec.dir / "capture.json").string(), *bad, bad - views.begin(), gain);
  rep.views = static_cast<int>(g.viewCount());
  rep.resumed = resumed;
  rep.images = imageCount;
  rep.pixels = pixels;
  rep.saturatedEverywhere = sat;
  rep.underexposedEverywhere = under;
  addProcessNotes(rep, camera, g);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // The light field does not say whether the run was resumed: the same bytes either way.
  LightFieldInfo info = processedInfo(spec, opt, responseMethod, rep);
  if (resumed > 0)
    rep.notes.push_back(fmt::format("resumed: {} of {} views and slides from {}", rep.resumed,
                                    spec.shots.size(), opt.workDir->string()));
  if (report) *report = rep;
  return LightField(g, info, views);
}

}  // namespace luxfield
