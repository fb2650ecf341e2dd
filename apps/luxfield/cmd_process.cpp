// luxfield process CAPTURE_DIR --out FILE: a capture folder (capture.json and camera images)
// into a light field: HDR merge, dark frames, rectification (B), downsampling, assembly.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/process/capture.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {
namespace {

struct ProcessArgs {
  std::string dir, out, response, weighting = "exposure", resolution;
  bool median = false, json = false, snapPitch = false;
  int supersample = 0;
};

void runProcess(const ProcessArgs& a) {
  {
    // Nothing of the capture folder is written over (capture.json, any image or dark frame).
    std::vector<fs::path> inputs;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(a.dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (it->is_regular_file(ec)) inputs.push_back(it->path());
    checkNotAnInput(a.out, inputs);
  }
  checkLightFieldOutput(a.out);
  const CaptureSpec spec = readCapture(a.dir);
  ProcessReport rep;
  ProcessOptions opt{a.median, std::nullopt, a.supersample, a.snapPitch};
  if (!a.response.empty()) opt.response = parseResponseMethod(a.response);
  opt.weighting = parseMergeWeighting(a.weighting);
  if (!a.resolution.empty()) opt.resolution = parseCountPair(a.resolution, "--resolution");
  const LightField lf = processCapture(spec, opt, &rep);
  writeLightField(a.out, lf);
  if (a.json) {
    const nlohmann::json j = {{"out", a.out},           {"views", rep.views},
                              {"images", rep.images},   {"darkFrames", rep.darkFrames},
                              {"response", rep.response}, {"homographyRmsPixels", rep.homographyRmsPixels},
                              {"pixels", rep.pixels},   {"saturatedEverywhere", rep.saturatedEverywhere},
                              {"underexposedEverywhere", rep.underexposedEverywhere},
                              {"seconds", rep.seconds}, {"notes", rep.notes}};
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (quiet()) return;
  for (const std::string& n : rep.notes) std::printf("  %s\n", n.c_str());
  const LightFieldGeometry& g = lf.geometry();
  std::printf("wrote %s: %d x %d views of %d x %d pixels (%s), %.1f s\n", a.out.c_str(), g.Nu, g.Nv, g.W, g.H,
              lf.info().unit.c_str(), rep.seconds);
}

}  // namespace

void addProcessCommand(CLI::App& app) {
  auto a = std::make_shared<ProcessArgs>();
  CLI::App* cmd = app.add_subcommand("process", "Turn a capture folder (capture.json + camera images) into a light field");
  cmd->add_option("capture", a->dir, "Capture folder (docs/CAPTURE.md)")->required();
  cmd->add_option("--out", a->out, "Light field file (.exr)")->required();
  cmd->add_option("--response", a->response, "Override camera.response: debevec or robertson (8-bit), linear");
  cmd->add_option("--weighting", a->weighting, "HDR merge weights: hat (Debevec-Malik), exposure (hat x exposure), robertson (hat x exposure^2)")->capture_default_str();
  cmd->add_flag("--median", a->median, "5x5 median filter on each merged camera image (setup B's dark-current noise)");
  cmd->add_option("--supersample", a->supersample, "Setup B: samples per output pixel and axis (default: automatic)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--resolution", a->resolution, "Output pixels WxH instead of capture.json's geometry.resolution (the window shift must stay whole pixels)");
  cmd->add_flag("--snap-pitch", a->snapPitch, "Setup B: resample the screen at a pitch that makes the window shift whole pixels");
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->callback([a] { runProcess(*a); });
}

}  // namespace luxfield::cli
