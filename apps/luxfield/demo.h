// The demo (luxfield demo): one Demo runs the report's sections in turn, each a method; they are
// spread over cmd_demo.cpp (the command, the stages, the report's shared parts),
// demo_measure.cpp (bases, filters, the simulated and planned measurements, convergence, the
// capture) and demo_consume.cpp (sampling and export, near against far, the ray file, the
// showcase renders). The report's prose is in demo_sections.json.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/camerasim.h"
#include "luxfield/acquire/plan.h"
#include "luxfield/acquire/rays.h"
#include "luxfield/acquire/setup.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/image/io.h"
#include "luxfield/image/metrics.h"
#include "luxfield/image/plot.h"
#include "luxfield/image/tonemap.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/nonnegative.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/photometry/eulumdat.h"
#include "luxfield/photometry/export.h"
#include "luxfield/photometry/ies.h"
#include "luxfield/photometry/polar_diagram.h"
#include "luxfield/photometry/summary.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/process/capture.h"
#include "luxfield/render/photonmap.h"
#include "luxfield/render/seeds.h"
#include "luxfield/sampling/chisquare.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/json.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/rng.h"
#include "luxfield/util/units.h"
#include "report.h"

namespace luxfield::cli {

// Setup B: the filter (grid step du) in a board, a screen window of `window` metres at W x W
// pixels, d behind S, the luminaire 20 mm in front; optionally with sensor noise and the median.
SimulationSpec setupB(double d, int views, double du, int W, double window, int maxSamples,
                      bool noisy, uint64_t seed);
// The report's prose (apps/luxfield/demo_sections.json), read once.
const nlohmann::json& demoText();
std::string fmtSeconds(double s);

class Demo {
 public:
  Demo(fs::path out, bool quick)
      : out_(std::move(out)),
        quick_(quick),
        report_("luxfield: accurate light source acquisition and rendering") {}

  // A timed stage; `paper` is the paper's figure for the same step, where it has one.
  void stage(const std::string& what, const std::string& paper, const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    timings_.push_back({what, fmtSeconds(s), paper});
    total_ += s;
    if (!quiet()) std::printf("  %-62s %8.2f s\n", what.c_str(), s);
  }

  int q(int full, int small) const { return quick_ ? small : full; }
  // A note after a section's figures, from demo_sections.json.
  void paragraph(const std::string& id) {
    const nlohmann::json& notes = demoText()["paragraphs"];
    LUXFIELD_CHECK(notes.contains(id));
    report_.paragraph(notes[id].get<std::string>());
  }
  // A section of the report with its title and opening from demo_sections.json.
  void section(const std::string& id) {
    const nlohmann::json& sections = demoText()["sections"];
    LUXFIELD_CHECK(sections.contains(id));
    report_.section(id, sections[id]["title"].get<std::string>(),
                    sections[id]["intro"].get<std::string>());
  }
  const fs::path& out() const { return out_; }
  Report& report() { return report_; }

  void run();

 private:
  void bases();
  void projector();
  void projectorSequence(const LightField& lf);
  void maglite();
  void exactAgainstApproximate(const LightField& lf);
  void accurate();
  Plan planFor(const std::string& name, const Luminaire& lum, double target, int res);
  void convergence();
  void capture();
  bool ownCaptureFolder() const;
  void sampling();
  void samplingHistograms(const LightField& lf, const EmissionSampler& sampler);
  void samplingMarginals(const std::vector<double>& hist, const std::vector<double>& expected,
                         int bins, double u0, double u1, double v0, double v1);
  void nearFar();
  std::vector<std::string> nearFarPlane(const Luminaire& lum, const LightField& lf,
                                        const IesProfile& ies, double k,
                                        std::array<PlotSeries*, 4> series);
  void rayFile();
  void rayFileProjections(const LightField& lf, const RayList& rays, const RayImportPlan& plan);
  void rayFileFarField(const LightField& lf, const RaySet& set, const fs::path& file);
  void rayFilePolar();
  // A far field's polar diagram (STEM_polar.svg) and its EULUMDAT file (STEM.ldt) beside the IES
  // file STEM.ies; returns the figure's picture and a caption sentence of its summary.
  // rMax: the outer ring in cd/klm (0: the diagram's own).
  std::pair<Report::Picture, std::string> farFieldPolar(const IesProfile& p,
                                                        const std::string& stem,
                                                        const std::string& title, double rMax = 0);
  void renders();
  void planBikeLight();
  std::vector<std::string> showcaseScene(const nlohmann::json& settings);
  PhotonRenderOptions showcaseOptions(double directRadius) const;

  struct PrefilterRun {
    std::string name;  // dual_8mm, box, pinhole
    LightField lf;
  };
  LightField simulateSetupA(const Luminaire& lum, const std::string& basis, Prefilter pre,
                            double dualWidth, double sensor, int res, int views);
  // Truth, reconstructions and error maps on one plane; returns the errors in order.
  std::vector<double> compareOnPlane(
      const std::string& prefix, const Luminaire& lum, const ProjectionSpec& plane,
      const std::vector<std::pair<std::string, const LightField*>>& lfs, const std::string& label,
      double truthAccuracy = 0);

  fs::path out_;
  bool quick_;
  Report report_;
  std::vector<std::vector<std::string>> timings_;
  double total_ = 0;
  std::vector<std::vector<std::string>> errorRows_;
  std::unique_ptr<LightField> magliteA_;
  std::unique_ptr<LightField> magliteAccurate_;  // the planned measurement (accurate())
  // The non-negative fields every consumer reads (docs/METHOD.md section 3.1), made when first
  // needed.
  std::unique_ptr<LightField> magliteANonNegative_, magliteAccurateNonNegative_;
  const LightField& magliteANonNegative() {
    if (!magliteANonNegative_)
      magliteANonNegative_ = std::make_unique<LightField>(makeNonNegative(*magliteA_));
    return *magliteANonNegative_;
  }
  const LightField& magliteAccurateNonNegative() {
    if (!magliteAccurateNonNegative_)
      magliteAccurateNonNegative_ =
          std::make_unique<LightField>(makeNonNegative(*magliteAccurate_));
    return *magliteAccurateNonNegative_;
  }
  void oneAnswer();
};

}  // namespace luxfield::cli
