#include "luxfield/process/check.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "luxfield/basis/dual.h"
#include "luxfield/basis/filters.h"
#include "luxfield/image/io.h"
#include "luxfield/process/capture.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/units.h"

namespace luxfield {

namespace fs = std::filesystem;

std::pair<double, double> expectedSlideScales(const CaptureSpec& spec) {
  if (spec.idealSlides) return {1.0, 1.0};
  const BasisPair pair = makeBasisPair(spec.basis);
  const double width = spec.slidesDualWidth.value_or(spec.geometry.du * pair.dualWidthInSteps());
  const FilterSlides s = makeFilterSlides(pair, {.dualWidth = width, .dpi = spec.slidesDpi});
  return {s.scalePositive, s.scaleNegative};
}

namespace {

// "DIR/capture.json: KEY"
std::string at(const CaptureSpec& spec, const std::string& key) {
  return (spec.dir / "capture.json").string() + ": " + key;
}

// A PNG's bit depth from its IHDR chunk (0 when the file is not a PNG or too short).
int pngBitDepth(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[26] = {};
  in.read(reinterpret_cast<char*>(b), sizeof b);
  if (!in || b[1] != 'P' || b[2] != 'N' || b[3] != 'G') return 0;
  return b[24];
}

// Camera codes (8-bit: 0..255) or raw linear values, one channel (the mean of RGB).
Image decodeGrey(const fs::path& path, bool linear) {
  const Image img = readImage(path);
  Image out(img.width(), img.height(), 1);
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      double v = 0;
      for (int c = 0; c < img.channels(); ++c) v += img.at(x, y, c);
      v /= img.channels();
      out.at(x, y, 0) = static_cast<float>(linear ? v : std::round(v * 255));
    }
  return out;
}

void checkSlides(const CaptureSpec& spec, CaptureCheck& out) {
  if (spec.prefilter != Prefilter::Dual) return;
  std::pair<double, double> want;
  try {
    want = expectedSlideScales(spec);
  } catch (const Error& e) {
    out.errors.push_back({at(spec, "slides"),
                          fmt::format("cannot compute the slides' scale factors: {}", e.what())});
    return;
  }
  out.expectedScalePositive = want.first;
  out.expectedScaleNegative = want.second;
  const std::string print =
      spec.idealSlides
          ? std::string("the exact signed filter (slides.ideal)")
          : fmt::format("the {} dual {} wide printed at {} dpi", spec.basis,
                        formatLength(spec.slidesDualWidth.value_or(
                            spec.geometry.du * makeBasisPair(spec.basis).dualWidthInSteps())),
                        spec.slidesDpi);
  for (const auto& [name, have, expected] :
       {std::tuple{"scalePositive", spec.scalePositive, want.first},
        std::tuple{"scaleNegative", spec.scaleNegative, want.second}}) {
    const double off = std::abs(have / expected - 1);
    const std::string where = at(spec, fmt::format("slides.{}", name));
    if (off > 0.01)
      out.errors.push_back(
          {where, fmt::format("{} does not belong to {}, whose slides have {} = {:.4f} ({:+.1f} %)",
                              have, print, name, expected, 100 * (have / expected - 1))});
    else if (off > 0.001)
      out.warnings.push_back(
          {where, fmt::format("{} is {:+.2f} % from {:.4f}, the value for {}", have,
                              100 * (have / expected - 1), expected, print)});
  }
}

// Brackets: duplicate files, duplicate exposures, the ratios between successive exposures.
void checkBrackets(const CaptureSpec& spec, CaptureCheck& out) {
  std::map<fs::path, std::string> used;
  for (const CaptureShot& shot : spec.shots) {
    const std::string what = fmt::format("view [{}, {}] {} slide", shot.m, shot.n, shot.slide);
    std::vector<double> rel;
    for (const CaptureExposure& e : shot.exposures) {
      const auto [it, fresh] = used.emplace(e.file.lexically_normal(), what);
      if (!fresh)
        out.errors.push_back(
            {(spec.dir / e.file).string(),
             fmt::format("used twice: by the {} and by the {}", it->second, what)});
      rel.push_back(e.relative());
    }
    std::sort(rel.begin(), rel.end());
    if (const std::string repeated = repeatedExposure(shot.exposures); !repeated.empty())
      out.errors.push_back({at(spec, "images"), fmt::format("the {} has {}", what, repeated)});
    for (size_t i = 1; i < rel.size(); ++i) {
      const double ratio = rel[i] / rel[i - 1];
      if (ratio > 16.5)
        out.warnings.push_back({at(spec, "images"),
                                fmt::format("the {} has a gap of {:.1f} stops between exposures "
                                            "(pixels between them may have no well-exposed sample)",
                                            what, std::log2(ratio))});
    }
  }
}

void checkGeometry(const CaptureSpec& spec, CaptureCheck& out) {
  const LightFieldGeometry& g = spec.geometry;
  for (const auto& [axis, step, pitch] :
       {std::tuple{"u", g.du, g.ds}, std::tuple{"v", g.dv, g.dt}}) {
    const double shift = step / pitch;
    if (std::abs(shift - std::round(shift)) > 1e-6 * std::max(1.0, shift)) {
      const std::string what = fmt::format(
          "the window moves {:.4f} output pixels per grid step along {} (must be whole)", shift,
          axis);
      if (spec.setup == Setup::B)
        out.warnings.push_back({at(spec, "geometry"), what, "snap pitch"});
      else
        out.errors.push_back({at(spec, "geometry"), what});
    }
  }
  if (spec.setup == Setup::B && out.cameraWidth > 0)
    for (size_t i = 0; i < spec.imagePoints.size(); ++i) {
      const Vec2 p = spec.imagePoints[i];
      if (!(p.x >= 0 && p.x <= out.cameraWidth && p.y >= 0 && p.y <= out.cameraHeight))
        out.errors.push_back(
            {at(spec, "camera"),
             fmt::format("reference point {} at ({}, {}) lies outside the {} x {} images", i, p.x,
                         p.y, out.cameraWidth, out.cameraHeight)});
    }
}

// Every image's header: readable, one size, one bit depth (8 for a recovered response).
void checkHeaders(const CaptureSpec& spec, CaptureCheck& out) {
  std::vector<fs::path> files;
  for (const CaptureDark& d : spec.darks) files.push_back(d.file);
  for (const CaptureShot& s : spec.shots)
    for (const CaptureExposure& e : s.exposures) files.push_back(e.file);
  out.images = static_cast<int>(files.size() - spec.darks.size());
  out.darkFrames = static_cast<int>(spec.darks.size());
  const bool linear = spec.response == ResponseMethod::Linear;
  std::map<std::pair<int, int>, int> sizes;
  std::map<int, int> depths;
  std::string firstSize;
  for (const fs::path& rel : files) {
    const fs::path p = spec.dir / rel;
    try {
      const ImageHeader h = readImageHeader(p);
      if (sizes.empty()) {
        out.cameraWidth = h.width;
        out.cameraHeight = h.height;
        firstSize = p.string();
      }
      if (++sizes[{h.width, h.height}] == 1 && sizes.size() > 1)
        out.errors.push_back(
            {p.string(), fmt::format("{} x {} pixels, but {} is {} x {}", h.width, h.height,
                                     firstSize, out.cameraWidth, out.cameraHeight)});
      const int depth = pngBitDepth(p);
      if (depth > 0) {
        if (depths.empty()) out.bitDepth = depth;
        ++depths[depth];
        if (!linear && depth != 8)
          out.errors.push_back(
              {p.string(),
               fmt::format(
                   "a {}-bit image, but camera.response \"{}\" is recovered from 8-bit images",
                   depth, toString(spec.response))});
      }
    } catch (const Error& e) {
      out.errors.push_back({"", e.what()});  // names the file
    }
  }
  // process refuses a capture of mixed depths (the black level is a code of one depth).
  if (depths.size() > 1)
    out.errors.push_back(
        {at(spec, "images"),
         fmt::format("images of {} different bit depths ({}-bit and {}-bit)", depths.size(),
                     depths.begin()->first, depths.rbegin()->first)});
}

// The brackets' pixels: coverage per shot, the contact sheet, the coverage plot.
void checkPixels(const CaptureSpec& spec, const CheckOptions& o, CaptureCheck& out) {
  const bool linear = spec.response == ResponseMethod::Linear;
  const LightFieldGeometry& g = spec.geometry;
  constexpr int kStep = 4, kThumb = 96, kCell = 24;
  const int tw = kThumb, th = out.cameraWidth > 0
                                  ? std::max(1, kThumb * out.cameraHeight / out.cameraWidth)
                                  : kThumb;
  out.contactSheet = Image(g.Nu * (tw + 2), g.Nv * (th + 2), 1, 0.0f);
  const int slides = spec.prefilter == Prefilter::Dual ? 2 : 1;
  out.coveragePlot = Image(g.Nu * slides * kCell, g.Nv * kCell, 3, 0.0f);
  out.shots.resize(spec.shots.size());
  std::mutex findings;
  parallelFor(0, static_cast<int64_t>(spec.shots.size()), [&](int64_t si) {
    const CaptureShot& shot = spec.shots[static_cast<size_t>(si)];
    ShotCheck& sc = out.shots[static_cast<size_t>(si)];
    sc.m = shot.m;
    sc.n = shot.n;
    sc.slide = shot.slide;
    sc.exposures = static_cast<int>(shot.exposures.size());
    std::vector<const CaptureExposure*> order;
    for (const CaptureExposure& e : shot.exposures) order.push_back(&e);
    std::sort(order.begin(), order.end(),
              [](auto* a, auto* b) { return a->relative() < b->relative(); });
    for (size_t i = 1; i < order.size(); ++i) {
      const double r = order[i]->relative() / order[i - 1]->relative();
      sc.smallestRatio = i == 1 ? r : std::min(sc.smallestRatio, r);
      sc.largestRatio = std::max(sc.largestRatio, r);
    }
    try {
      const Image shortest = decodeGrey(spec.dir / order.front()->file, linear);
      const Image longest =
          order.size() > 1 ? decodeGrey(spec.dir / order.back()->file, linear) : shortest;
      size_t n = 0, sat = 0, under = 0, covered = 0;
      for (int y = 0; y < shortest.height(); y += kStep)
        for (int x = 0; x < shortest.width(); x += kStep) {
          const bool s = shortest.at(x, y, 0) >= spec.saturation,
                     u = longest.at(x, y, 0) <= spec.underexposure;
          ++n;
          sat += s;
          under += u;
          covered += !s && !u;
        }
      sc.saturated = static_cast<double>(sat) / static_cast<double>(std::max<size_t>(1, n));
      sc.underexposed = static_cast<double>(under) / static_cast<double>(std::max<size_t>(1, n));
      sc.coverage = static_cast<double>(covered) / static_cast<double>(std::max<size_t>(1, n));
      // The contact sheet: the middle exposure, view (m, n) at column m, row Nv - 1 - n (n up).
      if (shot.slide != "negative") {
        const Image middle = decodeGrey(spec.dir / order[order.size() / 2]->file, linear);
        const double white = linear ? 1.0 : 255.0;
        const int x0 = shot.m * (tw + 2) + 1, y0 = (g.Nv - 1 - shot.n) * (th + 2) + 1;
        for (int y = 0; y < th; ++y)
          for (int x = 0; x < tw; ++x)
            out.contactSheet.at(x0 + x, y0 + y, 0) = static_cast<float>(std::min(
                1.0, middle.at(x * middle.width() / tw, y * middle.height() / th, 0) / white));
      }
      // The coverage plot: green where covered, red where saturated, blue where underexposed.
      const int slideIndex = shot.slide == "negative" ? 1 : 0;
      const int x0 = (shot.m * slides + slideIndex) * kCell, y0 = (g.Nv - 1 - shot.n) * kCell;
      for (int y = 2; y < kCell - 2; ++y)
        for (int x = slideIndex == 0 ? 2 : 1; x < kCell - (slideIndex == 0 && slides == 2 ? 1 : 2);
             ++x) {  // a view's two cells 2 px apart
          out.coveragePlot.at(x0 + x, y0 + y, 0) =
              static_cast<float>(std::min(1.0, 20 * sc.saturated));
          out.coveragePlot.at(x0 + x, y0 + y, 1) = static_cast<float>(sc.coverage);
          out.coveragePlot.at(x0 + x, y0 + y, 2) = static_cast<float>(sc.underexposed);
        }
      if (sc.saturated > o.saturatedWarning) {
        std::lock_guard lock(findings);
        out.warnings.push_back({(spec.dir / order.front()->file).string(),
                                fmt::format("{:.2f} % of the pixels are saturated in the shortest "
                                            "exposure of view [{}, {}] {} "
                                            "(add a shorter one)",
                                            100 * sc.saturated, shot.m, shot.n, shot.slide)});
      }
    } catch (const Error& e) {
      std::lock_guard lock(findings);
      out.errors.push_back({"", e.what()});  // names the file
    }
  });
  std::sort(out.warnings.begin(), out.warnings.end(),
            [](const auto& a, const auto& b) { return a.where < b.where; });
}

// The dark frames against camera.blackLevel (8-bit codes): a pedestal nobody declared, or a
// black level above what the camera shows with the shutter closed.
void checkBlackLevel(const CaptureSpec& spec, CaptureCheck& out) {
  if (spec.darks.empty() || spec.response == ResponseMethod::Linear) return;
  const CaptureDark* shortest = &spec.darks.front();
  for (const CaptureDark& d : spec.darks)
    if (d.time < shortest->time) shortest = &d;
  const fs::path file = spec.dir / shortest->file;
  try {
    const Image dark = decodeGrey(file, false);
    std::vector<float> v(dark.data().begin(), dark.data().end());
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    out.darkMedianCode = v[v.size() / 2];
    if (spec.blackLevel == 0 && out.darkMedianCode >= 6)
      out.warnings.push_back(
          {file.string(),
           fmt::format(
               "the shortest dark frame sits at code {:g}: if the camera has a black level, "
               "declare it (camera.blackLevel)",
               out.darkMedianCode)});
    else if (spec.blackLevel > 0 && out.darkMedianCode < spec.blackLevel - 2)
      out.warnings.push_back(
          {file.string(),
           fmt::format("the shortest dark frame sits at code {:g}, below camera.blackLevel {:g}",
                       out.darkMedianCode, spec.blackLevel)});
  } catch (const Error& e) {
    out.errors.push_back({"", e.what()});
  }
}

// What `process` refuses before it reads a pixel (process/capture.h): the same code. Setup B's
// window shift that is not whole is a warning above (process --snap-pitch), so the rest is
// checked as that option would process it.
void checkPreflight(const CaptureSpec& spec, CaptureCheck& out) {
  ProcessOptions opt;
  const LightFieldGeometry& g = spec.geometry;
  for (const auto& [step, pitch] : {std::pair{g.du, g.ds}, std::pair{g.dv, g.dt}})
    if (spec.setup == Setup::B &&
        std::abs(step / pitch - std::round(step / pitch)) > 1e-6 * std::max(1.0, step / pitch))
      opt.snapPitch = true;
  try {
    preflightCapture(spec, opt, out.cameraWidth, out.cameraHeight);
  } catch (const Error& e) {
    out.errors.push_back({"", e.what()});  // names the file and key
  }
}

void estimate(const CaptureSpec& spec, CaptureCheck& out) {
  // docs/PERFORMANCE.md: about 30 M camera pixels a second on 2 cores
  // (BM_ProcessSetupB9x7Views2000px).
  const double cores = std::max(1u, std::thread::hardware_concurrency());
  const double pixels = static_cast<double>(out.cameraWidth) * out.cameraHeight;
  out.estimatedSeconds = (out.images + out.darkFrames) * pixels / (15e6 * cores);
  const LightFieldGeometry& g = spec.geometry;
  const double views = static_cast<double>(g.viewCount()) * g.W * g.H * 3 * 4;
  size_t bracket = 0;
  for (const CaptureShot& s : spec.shots) bracket = std::max(bracket, s.exposures.size());
  out.estimatedBytes = views + cores * static_cast<double>(bracket + 2) * pixels * 3 * 4 +
                       out.darkFrames * pixels * 3 * 4;
}

}  // namespace

CaptureCheck checkCapture(const fs::path& dir, const CheckOptions& options) {
  CaptureCheck out;
  try {
    out.spec = readCapture(dir);
  } catch (const Error& e) {
    out.errors.push_back({"", e.what()});  // readCapture names the file and key
    return out;
  }
  const CaptureSpec& spec = *out.spec;
  checkSlides(spec, out);
  checkBrackets(spec, out);
  checkHeaders(spec, out);
  checkGeometry(spec, out);
  if (out.errors.empty() && out.cameraWidth > 0) checkPreflight(spec, out);
  estimate(spec, out);
  if (options.pixels && out.errors.empty()) {
    checkBlackLevel(spec, out);
    checkPixels(spec, options, out);
  }
  return out;
}

nlohmann::json CaptureCheck::toJson() const {
  auto list = [](const std::vector<CheckFinding>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const CheckFinding& f : v) {
      a.push_back({{"where", f.where}, {"what", f.what}});
      if (!f.option.empty()) a.back()["option"] = f.option;
    }
    return a;
  };
  nlohmann::json shotsJson = nlohmann::json::array();
  for (const ShotCheck& s : shots)
    shotsJson.push_back({{"view", {s.m, s.n}},
                         {"slide", s.slide},
                         {"exposures", s.exposures},
                         {"coverage", s.coverage},
                         {"saturated", s.saturated},
                         {"underexposed", s.underexposed},
                         {"smallestRatio", s.smallestRatio},
                         {"largestRatio", s.largestRatio}});
  nlohmann::json j = {{"ok", ok()},
                      {"errors", list(errors)},
                      {"warnings", list(warnings)},
                      {"images", images},
                      {"darkFrames", darkFrames},
                      {"camera", {cameraWidth, cameraHeight}},
                      {"bitDepth", bitDepth},
                      {"darkMedianCode", darkMedianCode},
                      {"estimatedSeconds", estimatedSeconds},
                      {"estimatedBytes", estimatedBytes},
                      {"shots", shotsJson}};
  if (spec && spec->prefilter == Prefilter::Dual)
    j["slides"] = {{"scalePositive", spec->scalePositive},
                   {"scaleNegative", spec->scaleNegative},
                   {"expectedScalePositive", expectedScalePositive},
                   {"expectedScaleNegative", expectedScaleNegative}};
  return j;
}

}  // namespace luxfield
