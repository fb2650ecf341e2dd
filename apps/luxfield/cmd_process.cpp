// luxfield process CAPTURE_DIR --out FILE: a capture folder (capture.json and camera images)
// into a light field: HDR merge, dark frames, rectification (B), downsampling, assembly.
// luxfield check CAPTURE_DIR [--json] [--out DIR]: what can be known before processing.
// luxfield calibrate CAPTURE_DIR --reference REF --out NEW_DIR: the gain from a reference.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "luxfield/image/io.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/process/calibrate.h"
#include "luxfield/process/capture.h"
#include "luxfield/process/check.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {
namespace {

struct ProcessArgs {
  std::string dir, out, response, weighting = "exposure", resolution;
  bool median = false, json = false, snapPitch = false, acceptWarnings = false, resume = false;
  int supersample = 0, stopAfter = 0;
};

// Every file of the capture folder: nothing of it is written over.
std::vector<fs::path> captureFiles(const std::string& dir) {
  std::vector<fs::path> inputs;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec)) inputs.push_back(it->path());
  return inputs;
}

// A finding as the CLI prints it: with the flag of the option that resolves it.
std::string findingLine(const CheckFinding& f) {
  return f.option.empty() ? f.line() : f.line() + "; process needs " + flagOf(f.option);
}

// `luxfield check`'s checks that need no pixels: the first error refuses the folder.
CaptureCheck checkedCapture(const std::string& dir) {
  CaptureCheck check = checkCapture(dir, {.pixels = false});
  if (!check.ok())
    fail("{}{}", check.errors.front().line(),
         check.errors.size() > 1
             ? fmt::format(" (and {} more: luxfield check {})", check.errors.size() - 1, dir)
             : "");
  return check;
}

// The views and slides a work folder holds.
size_t keptParts(const fs::path& work) {
  size_t parts = 0;
  for (const auto& e : fs::directory_iterator(work)) parts += e.path().extension() == ".part";
  return parts;
}

// A finished work folder: the parts and the marker luxfield wrote (view_MMMM_NNNN_SLIDE.part,
// their temporary files, luxfield-process-work) are removed, then the folder if nothing else is
// left in it; anything else someone put there stays, and is named.
void removeWorkFolder(const fs::path& work) {
  std::error_code ec;
  std::vector<fs::path> others;
  for (const auto& e : fs::directory_iterator(work, ec)) {
    const std::string name = e.path().filename().string();
    const bool ours = name == "luxfield-process-work" ||
                      ((name.rfind("view_", 0) == 0 || name.rfind(".view_", 0) == 0) &&
                       name.find(".part") != std::string::npos && e.is_regular_file(ec));
    if (ours)
      fs::remove(e.path(), ec);
    else
      others.push_back(e.path());
  }
  if (others.empty()) {
    fs::remove(work, ec);
  } else if (!quiet()) {
    std::fprintf(stderr, "note: %s is kept: it holds %zu files luxfield did not write (%s%s)\n",
                 work.string().c_str(), others.size(), others.front().filename().string().c_str(),
                 others.size() > 1 ? ", ..." : "");
  }
}

// The work folder beside the output (FILE.work): a new one, or one of an interrupted run kept
// with --resume; never a folder luxfield did not make.
fs::path openWorkFolder(const ProcessArgs& a) {
  const fs::path work = a.out + ".work";
  const fs::path marker = work / "luxfield-process-work";
  if (fs::exists(work)) {
    if (!fs::exists(marker))
      fail("--out: {} exists and is not a luxfield work folder; it is not replaced", work.string());
    if (!a.resume) {
      const size_t parts = keptParts(work);
      fail(
          "--out: {} holds {} views of an interrupted run: add --resume to keep them (or remove "
          "the folder)",
          work.string(), parts);
    }
  }
  checkNotAnInput(marker, captureFiles(a.dir));
  fs::create_directories(work);
  writeTextFileAtomic(marker,
                      "luxfield process work folder of " + fs::absolute(a.dir).string() + "\n");
  return work;
}

void printProcessReport(const ProcessArgs& a, const LightField& lf, const ProcessReport& rep) {
  if (a.json) {
    const nlohmann::json j = {{"out", a.out},
                              {"views", rep.views},
                              {"images", rep.images},
                              {"darkFrames", rep.darkFrames},
                              {"response", rep.response},
                              {"homographyRmsPixels", rep.homographyRmsPixels},
                              {"pixels", rep.pixels},
                              {"saturatedEverywhere", rep.saturatedEverywhere},
                              {"underexposedEverywhere", rep.underexposedEverywhere},
                              {"seconds", rep.seconds},
                              {"resumed", rep.resumed},
                              {"notes", rep.notes}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (quiet()) return;
  for (const std::string& n : rep.notes) std::printf("  %s\n", n.c_str());
  const LightFieldGeometry& g = lf.geometry();
  std::printf("wrote %s: %d x %d views of %d x %d pixels (%s), %.1f s\n", a.out.c_str(), g.Nu, g.Nv,
              g.W, g.H, lf.info().unit.c_str(), rep.seconds);
}

void runProcess(const ProcessArgs& a) {
  // The light field and its work folder (FILE.work beside it) stay out of the capture folder.
  checkOutsideFolder(a.out, a.dir, "--out", "the capture folder");
  checkNotAnInput(a.out, captureFiles(a.dir));
  checkLightFieldOutput(a.out);
  // The checks of `luxfield check` that need no pixels first: an error refuses the folder, a
  // warning too unless accepted (the merge itself counts saturated and underexposed pixels).
  const CaptureCheck check = checkedCapture(a.dir);
  for (const CheckFinding& w : check.warnings) {
    if (a.snapPitch && w.option == "snap pitch") continue;
    if (!a.acceptWarnings)
      fail("{} (a warning: --accept-warnings processes the capture anyway)", findingLine(w));
    if (!quiet()) std::fprintf(stderr, "warning: %s\n", findingLine(w).c_str());
  }
  const CaptureSpec& spec = *check.spec;
  ProcessReport rep;
  ProcessOptions opt{a.median, std::nullopt, a.supersample, a.snapPitch};
  if (!a.response.empty()) opt.response = parseResponseMethod(a.response);
  opt.weighting = parseMergeWeighting(a.weighting);
  if (!a.resolution.empty()) opt.resolution = parseCountPair(a.resolution, "--resolution");
  // The work folder beside the output keeps every view as it is done (an interrupted run loses
  // nothing with --resume); it is removed once the light field is written.
  // What process refuses before reading a pixel is refused before the work folder exists: a
  // corrected command then runs without --resume.
  preflightCapture(spec, opt, check.cameraWidth, check.cameraHeight);
  const fs::path work = openWorkFolder(a);
  opt.workDir = work;
  opt.resume = a.resume;
  opt.stopAfter = a.stopAfter;
  const LightField lf = [&] {
    try {
      return processCapture(spec, opt, &rep);
    } catch (const Interrupted&) {
      const size_t parts = keptParts(work);
      fail(
          "{} stopped{} with {} of {} views and slides kept in {}: run it again with --resume to "
          "finish",
          a.dir,
          a.stopAfter > 0 ? fmt::format(" after {} (--stop-after)", a.stopAfter) : std::string(),
          parts, spec.shots.size(), work.string());
    }
  }();
  writeLightField(a.out, lf);
  removeWorkFolder(work);
  printProcessReport(a, lf, rep);
}

}  // namespace

void addProcessCommand(CLI::App& app) {
  auto a = std::make_shared<ProcessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "process", "Turn a capture folder (capture.json + camera images) into a light field");
  cmd->add_option("capture", a->dir, "Capture folder (docs/CAPTURE.md)")->required();
  cmd->add_option("--out", a->out, "Light field file (.exr)")->required();
  cmd->add_option("--response", a->response,
                  "Override camera.response: debevec or robertson (8-bit), linear");
  cmd->add_option("--weighting", a->weighting,
                  "HDR merge weights: hat (Debevec-Malik), exposure (hat x exposure), robertson "
                  "(hat x exposure^2)")
      ->capture_default_str();
  cmd->add_flag("--median", a->median,
                "5x5 median filter on each merged camera image (setup B's dark-current noise)");
  cmd->add_option("--supersample", a->supersample,
                  "Setup B: samples per output pixel and axis (default: automatic)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--resolution", a->resolution,
                  "Output pixels WxH instead of capture.json's geometry.resolution (the window "
                  "shift must stay whole pixels)");
  cmd->add_flag("--snap-pitch", a->snapPitch,
                "Setup B: resample the screen at a pitch that makes the window shift whole pixels");
  cmd->add_flag(
      "--resume", a->resume,
      "Keep the views an interrupted run left in OUT.work (each verified) and process the rest");
  cmd->add_option("--stop-after", a->stopAfter,
                  "Stop after processing this many views and slides (kept for --resume): a long "
                  "run in sessions")
      ->check(CLI::Range(0, 1 << 30));
  cmd->add_flag("--accept-warnings", a->acceptWarnings,
                "Process even when `luxfield check` warns (never when it finds an error)");
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->callback([a] { runProcess(*a); });
}

namespace {

struct CheckArgs {
  std::string dir, out;
  bool json = false;
};

void runCheck(const CheckArgs& a) {
  if (!a.out.empty()) {
    for (const char* name : {"contact_sheet.png", "coverage.png"})
      checkNotAnInput(fs::path(a.out) / name, captureFiles(a.dir));
  }
  const CaptureCheck c = checkCapture(a.dir);
  if (!a.out.empty() && c.ok()) {
    fs::create_directories(a.out);
    writePng(fs::path(a.out) / "contact_sheet.png", c.contactSheet);
    writePng(fs::path(a.out) / "coverage.png", c.coveragePlot);
  }
  if (a.json) {
    std::printf("%s\n", c.toJson().dump(2).c_str());
  } else {
    for (const CheckFinding& e : c.errors) std::printf("error: %s\n", e.line().c_str());
    for (const CheckFinding& w : c.warnings) std::printf("warning: %s\n", findingLine(w).c_str());
    if (c.spec) {
      const LightFieldGeometry& g = c.spec->geometry;
      std::printf("%s: setup %s, %d x %d views, %d images and %d dark frames of %d x %d pixels",
                  a.dir.c_str(), toString(c.spec->setup).c_str(), g.Nu, g.Nv, c.images,
                  c.darkFrames, c.cameraWidth, c.cameraHeight);
      if (c.bitDepth > 0) std::printf(" (%d-bit)", c.bitDepth);
      std::printf("\n");
      if (c.spec->prefilter == Prefilter::Dual)
        std::printf("  slides: scale factors %.4f / %.4f (the basis and print give %.4f / %.4f)\n",
                    c.spec->scalePositive, c.spec->scaleNegative, c.expectedScalePositive,
                    c.expectedScaleNegative);
      if (!c.shots.empty()) {
        double worst = 1, sat = 0;
        for (const ShotCheck& s : c.shots) {
          worst = std::min(worst, s.coverage);
          sat = std::max(sat, s.saturated);
        }
        std::printf(
            "  exposure coverage: lowest %.1f %% of a view's pixels; saturated in a shortest "
            "exposure: at most %.2f %%\n",
            100 * worst, 100 * sat);
      }
      std::printf("  processing: about %.0f s and %.2f GB on this machine\n", c.estimatedSeconds,
                  c.estimatedBytes / 1e9);
      if (!a.out.empty() && c.ok())
        std::printf("  wrote %s/contact_sheet.png and %s/coverage.png\n", a.out.c_str(),
                    a.out.c_str());
    }
    std::printf("%s: %zu errors, %zu warnings\n", c.ok() ? "ok" : "not ready", c.errors.size(),
                c.warnings.size());
  }
  if (!c.ok())
    fail("{}: not ready for processing: {} error{} ({})", a.dir, c.errors.size(),
         c.errors.size() == 1 ? "" : "s", a.json ? "in the JSON above" : "listed above");
}

}  // namespace

void addCheckCommand(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand("check",
                                     "Check a capture folder before processing it: files, "
                                     "brackets, slides, geometry, exposure coverage");
  cmd->add_option("capture", a->dir, "Capture folder (docs/CAPTURE.md)")->required();
  cmd->add_option("--out", a->out,
                  "Folder for contact_sheet.png (every view's middle exposure) and coverage.png "
                  "(per view and slide)");
  cmd->add_flag("--json", a->json, "Print the findings and statistics as JSON");
  cmd->callback([a] { runCheck(*a); });
}

namespace {

struct CalibrateArgs {
  std::string dir, reference, out;
  bool json = false;
};

void runCalibrate(const CalibrateArgs& a) {
  const CaptureCheck check = checkedCapture(a.dir);
  const CaptureSpec& spec = *check.spec;
  const ReferenceSpec ref = readReference(a.reference, spec);
  checkOutsideFolder(a.out, a.dir, "--out", "the capture folder");
  checkNotAnInput(fs::path(a.out) / "capture.json", captureFiles(a.dir));
  const CalibrationResult r = calibrateCapture(spec, ref);
  writeCalibratedCapture(spec, ref, r, a.out);
  if (a.json) {
    const nlohmann::json j = {{"out", a.out},
                              {"gain", r.gain},
                              {"channelGain", r.channelGain},
                              {"pixels", r.pixels},
                              {"pixelSpread", r.spread},
                              {"region", r.region},
                              {"previousGain", spec.gain},
                              {"notes", r.notes}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (quiet()) return;
  for (const std::string& n : r.notes) std::printf("  %s\n", n.c_str());
  if (spec.gain > 0)
    std::printf("  capture.json had gain %.6g: %+.2f %%\n", spec.gain,
                100 * (r.gain / spec.gain - 1));
  std::printf(
      "wrote %s/capture.json%s: camera.gain %.6g; next: luxfield process %s --out LIGHTFIELD.exr\n",
      a.out.c_str(), r.response.linear.empty() ? "" : " and response.json", r.gain, a.out.c_str());
}

}  // namespace

void addCalibrateCommand(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Derive a capture's camera.gain from photographs of a reference of known irradiance");
  cmd->add_option("capture", a->dir, "Capture folder (docs/CAPTURE.md); only read")->required();
  cmd->add_option("--reference", a->reference, "Reference folder (reference.json) or its JSON file")
      ->required();
  cmd->add_option("--out", a->out,
                  "New capture folder: capture.json with the gain (and response.json), pointing at "
                  "the original images")
      ->required();
  cmd->add_flag("--json", a->json, "Print the result as JSON");
  cmd->callback([a] { runCalibrate(*a); });
}

}  // namespace luxfield::cli
