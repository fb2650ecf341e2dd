// luxfield study convergence --out DIR: how fast the measured light field converges to the
// virtual luminaire's truth as the view grid is refined, per setup and prefilter.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/simulate.h"
#include "luxfield/image/plot.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/luminaire/projector.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {

std::vector<std::string> splitList(const std::string& s, const std::string& what) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t c = s.find(',', start);
    const std::string part =
        s.substr(start, c == std::string::npos ? std::string::npos : c - start);
    if (part.empty()) fail("{}: empty item in '{}'", what, s);
    out.push_back(part);
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return out;
}

StudyLuminaire studyLuminaire(const Luminaire& lum, const ConvergenceOptions& o) {
  StudyLuminaire s;
  s.isProjector = dynamic_cast<const SlideProjector*>(&lum) != nullptr;
  s.far = farPlaneDistance(lum);
  const BeamExtent planesBeam = beamExtent(lum, o.gap, kCoverageQuantile);
  s.planes = {evaluationPlane(lum, "far", s.far, o.resolution, planesBeam, o.gap),
              evaluationPlane(lum, "near", s.far / 4, o.resolution, planesBeam, o.gap)};
  s.beam = planesBeam;
  const BeamExtent& b = planesBeam;
  s.tails = beamExtent(lum, o.gap, 5e-5);
  s.half = std::max({std::abs(b.uMin), std::abs(b.uMax), std::abs(b.vMin), std::abs(b.vMax)});
  s.pFar = s.planes[0].plane.width / s.planes[0].plane.resX;
  return s;
}

SimulationSpec studySpec(const StudyLuminaire& study, const std::string& setupName,
                         const std::string& preName, int N, const ConvergenceOptions& o) {
  const double far = study.far, half = study.half, pFar = study.pFar;
  const BeamExtent& tails = study.tails;
  const std::vector<EvaluationPlane>& planes = study.planes;
  const bool isProjector = study.isProjector;
  SimulationSpec spec;
  spec.setup = setupName == "B" ? Setup::B : Setup::A;
  spec.prefilter = parsePrefilter(preName);
  spec.basis = spec.prefilter == Prefilter::Dual ? "bellq" : "hat";
  spec.seed = o.seed;
  LightFieldGeometry& g = spec.geometry;
  g.zS = o.gap;
  g.d = spec.setup == Setup::B ? far - o.gap : o.sensorDistance;
  // M pixels: the far plane's evaluation pitch (as seen from S) split k times, k the smallest
  // power of two that makes them no larger than the grid step, so that in setup B they stay
  // aligned with the far plane's pixels; the grid step a whole number of them.
  const double need = 2 * half / (N - 1);
  const double ds0 = pFar * g.d / (far - o.gap);
  int k = 1;
  while (ds0 / k > need * (1 + 1e-9)) k *= 2;
  const double ds = ds0 / k;
  const int n = std::max(1, static_cast<int>(std::lround(need / ds)));
  const double du = n * ds;
  g.Nu = g.Nv = N;
  g.du = g.dv = du;
  g.ds = g.dt = ds;
  g.sw = g.sh = n;
  spec.idealFilter = true;  // the print's part is negligible (the budget measures it) and the exact
                            // integral is faster
  const double dualHalf = spec.prefilter == Prefilter::Dual ? 2.0 : 0.5;
  const double slopeX = std::min(std::max(std::abs(tails.sxMin), std::abs(tails.sxMax)),
                                 (0.5 * planes[0].plane.width + half) / (far - o.gap));
  const double slopeY = std::min(std::max(std::abs(tails.syMin), std::abs(tails.syMax)),
                                 (0.5 * planes[0].plane.height + half) / (far - o.gap));
  g.W = 2 * static_cast<int>(std::ceil((g.d * slopeX + dualHalf * du + 2 * g.ds) / g.ds));
  g.H = 2 * static_cast<int>(std::ceil((g.d * slopeY + dualHalf * du + 2 * g.ds) / g.ds));
  if (isProjector) {
    spec.integrator = Integrator::Exact;
  } else if (spec.prefilter == Prefilter::Pinhole) {
    spec.integrator = Integrator::MonteCarlo;
    spec.accuracy = o.samplingAccuracy;
    spec.maxSamplesPerPixel = 64;
  } else {
    spec.integrator = Integrator::Forward;
    spec.accuracy = o.samplingAccuracy;
    spec.maxPhotons = o.maxPhotons;
  }
  return spec;
}

ConvergenceResult runConvergenceStudy(
    const ConvergenceOptions& o,
    const std::function<void(const ConvergenceResult&)>& afterLuminaire) {
  ConvergenceResult result;
  for (const std::string& name : o.luminaires) {
    const auto lum = makeLuminaire(name);
    const StudyLuminaire study = studyLuminaire(*lum, o);
    const std::vector<EvaluationPlane>& planes = study.planes;
    std::vector<Image> truth;
    for (const EvaluationPlane& e : planes) {
      GroundTruthSpec gt;
      gt.plane = e.plane;
      gt.targetRelativeRmse = o.truthAccuracy;
      gt.maxPhotons = int64_t{1} << 28;
      truth.push_back(projectLuminaire(*lum, gt).irradiance);
    }
    for (const std::string& setupName : o.setups)
      for (const std::string& preName : o.prefilters)
        for (int N : o.levels) {
          ConvergenceRun run;
          run.luminaire = name;
          run.setup = setupName;
          run.prefilter = preName;
          run.views = N;
          const SimulationSpec spec = studySpec(study, setupName, preName, N, o);
          const LightFieldGeometry& g = spec.geometry;
          run.photographs = N * N * (spec.prefilter == Prefilter::Dual ? 2 : 1) * 3;
          run.pixelViews = static_cast<double>(N) * N * g.W * g.H;
          const double cost =
              run.pixelViews * (spec.integrator == Integrator::MonteCarlo ? 64.0 : 1.0);
          if (cost > o.maxCost) {
            run.skipped = fmt::format(
                "{:.3g} M view pixels{}: above the study's limit", run.pixelViews / 1e6,
                spec.integrator == Integrator::MonteCarlo ? " by backward Monte Carlo" : "");
            result.runs.push_back(run);
            continue;
          }
          const auto t0 = std::chrono::steady_clock::now();
          const LightField lf = simulate(*lum, spec);
          run.seconds =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          for (size_t i = 0; i < planes.size(); ++i)
            run.error.push_back(relativeRmseY(project(lf, planes[i].plane), truth[i]));
          if (!quiet())
            std::printf("  %-16s setup %s %-8s %2d x %-2d views: far %.4f near %.4f (%.1f s)\n",
                        name.c_str(), setupName.c_str(), preName.c_str(), N, N, run.error[0],
                        run.error[1], run.seconds);
          result.runs.push_back(run);
        }
    if (afterLuminaire) afterLuminaire(result);
  }
  return result;
}

// Least-squares slope of log(error) against log(x) over the runs that ran.
double convergenceRate(const std::vector<std::pair<double, double>>& xe) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& [x, e] : xe) {
    if (!(x > 0) || !(e > 0)) continue;
    const double lx = std::log(x), ly = std::log(e);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  if (n < 2) return 0;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// Every run as JSON.
nlohmann::json convergenceRuns(const ConvergenceResult& r) {
  nlohmann::json runs = nlohmann::json::array();
  for (const ConvergenceRun& x : r.runs) {
    nlohmann::json j = {{"luminaire", x.luminaire},     {"setup", x.setup},
                        {"prefilter", x.prefilter},     {"views", x.views},
                        {"photographs", x.photographs}, {"viewPixels", x.pixelViews}};
    if (!x.skipped.empty())
      j["skipped"] = x.skipped;
    else {
      j["far"] = x.error[0];
      j["near"] = x.error[1];
      j["seconds"] = x.seconds;
    }
    runs.push_back(j);
  }
  return runs;
}

// One luminaire, setup and plane: its table rows (md), rates and the plots against the views per
// axis and the photographs.
void convergencePlane(const ConvergenceOptions& o, const ConvergenceResult& r,
                      const std::string& lum, const std::string& setup, int plane,
                      const std::filesystem::path& dir, std::string& md, nlohmann::json& rates) {
  const uint32_t colours[3] = {0x2ca02c, 0x1f77b4, 0xd62728};
  Plot pn, pp;
  pn.title = fmt::format("{}, setup {}, {} plane", lum, setup, plane == 0 ? "far" : "near");
  pn.xLabel = "log10 of the views per axis N";
  pp.title = pn.title;
  pp.xLabel = "log10 of the number of photographs";
  pn.yLabel = pp.yLabel = "log10 of the relative RMSE of the luminance";
  for (size_t k = 0; k < o.prefilters.size(); ++k) {
    const std::string& pre = o.prefilters[k];
    PlotSeries sn, sp;
    std::vector<std::pair<double, double>> xe;
    std::string row =
        fmt::format("| {} | {} | {} | {} |", lum, setup, pre, plane == 0 ? "far" : "near");
    for (int N : o.levels) {
      const ConvergenceRun* run = nullptr;
      for (const ConvergenceRun& x : r.runs)
        if (x.luminaire == lum && x.setup == setup && x.prefilter == pre && x.views == N) run = &x;
      if (!run || !run->skipped.empty()) {
        row += " - |";
        continue;
      }
      const double e = run->error[static_cast<size_t>(plane)];
      row += fmt::format(" {:.4f} |", e);
      xe.push_back({static_cast<double>(N), e});
      sn.x.push_back(std::log10(N));
      sn.y.push_back(std::log10(std::max(e, 1e-6)));
      sp.x.push_back(std::log10(run->photographs));
      sp.y.push_back(std::log10(std::max(e, 1e-6)));
    }
    const double rate = convergenceRate(xe);
    row += fmt::format(" {:.2f} |\n", rate);
    md += row;
    rates.push_back({{"luminaire", lum},
                     {"setup", setup},
                     {"prefilter", pre},
                     {"plane", plane == 0 ? "far" : "near"},
                     {"rate", rate}});
    sn.label = sp.label = fmt::format("{} (rate {:.2f})", pre, rate);
    sn.rgb = sp.rgb = colours[k % 3];
    pn.series.push_back(sn);
    pp.series.push_back(sp);
  }
  for (Plot* p : {&pn, &pp}) {
    p->width = 520;
    p->height = 360;
    p->zeroLine = false;
  }
  const std::string base =
      fmt::format("convergence_{}_{}_{}", lum, setup, plane == 0 ? "far" : "near");
  writePlot(dir / (base + ".svg"), pn);
  writePlot(dir / (base + ".png"), pn);
  writePlot(dir / (base + "_photos.svg"), pp);
}

void writeConvergence(const ConvergenceOptions& o, const ConvergenceResult& r,
                      const std::filesystem::path& dir) {
  ensureOutputDirectory(dir);
  OutputBatch batch;
  const nlohmann::json runs = convergenceRuns(r);
  std::string md = "| luminaire | setup | prefilter | plane | ";
  for (int N : o.levels) md += fmt::format("{0} x {0} | ", N);
  md += "rate (error ~ N^rate) |\n|---|---|---|---|";
  for (size_t i = 0; i < o.levels.size(); ++i) md += "---|";
  md += "---|\n";
  nlohmann::json rates = nlohmann::json::array();
  for (const std::string& lum : o.luminaires)
    for (const std::string& setup : o.setups)
      for (int plane = 0; plane < 2; ++plane)
        convergencePlane(o, r, lum, setup, plane, dir, md, rates);
  const nlohmann::json all = {{"levels", o.levels},
                              {"runs", runs},
                              {"rates", rates},
                              {"resolution", o.resolution},
                              {"samplingAccuracy", o.samplingAccuracy},
                              {"truthAccuracy", o.truthAccuracy}};
  writeTextFileAtomic(dir / "convergence.json", all.dump(2) + "\n");
  writeTextFileAtomic(dir / "convergence.md", md);
  (void)batch;
}

namespace {

struct StudyArgs {
  std::string out, luminaires = "slide-projector,maglite,led-flashlight,bike-light", setups = "A,B",
                   prefilters = "dual,box,pinhole", levels = "5,9,17,33", gap = "20mm";
  int resolution = 100;
  double samplingAccuracy = 0.05, truthAccuracy = 0.01, maxCost = 2e8;
  int64_t maxPhotons = int64_t{1} << 25;
  uint64_t seed = 1;
};

void runStudy(const StudyArgs& a) {
  if (a.out.empty()) fail("study convergence: --out DIR is required");
  ConvergenceOptions o;
  o.luminaires = splitList(a.luminaires, "--luminaires");
  for (const std::string& l : o.luminaires) makeLuminaire(l);
  o.setups = splitList(a.setups, "--setups");
  for (const std::string& s : o.setups)
    if (s != "A" && s != "B") fail("--setups: A or B, got '{}'", s);
  o.prefilters = splitList(a.prefilters, "--prefilters");
  for (const std::string& p : o.prefilters) parsePrefilter(p);
  for (const std::string& l : splitList(a.levels, "--levels")) {
    const int n = static_cast<int>(parseNumber(l, "--levels"));
    if (n < 3 || n > 129 || n != parseNumber(l, "--levels"))
      fail("--levels: '{}' is not a view count in [3, 129]", l);
    o.levels.push_back(n);
  }
  if (o.levels.size() < 2) fail("--levels: at least two levels to fit a rate");
  if (a.resolution < 16 || a.resolution > 1024)
    fail("--resolution: {} is outside [16, 1024]", a.resolution);
  o.resolution = a.resolution;
  o.gap = parsePositiveLength(a.gap, "--gap");
  o.samplingAccuracy = a.samplingAccuracy;
  o.truthAccuracy = a.truthAccuracy;
  o.maxCost = a.maxCost;
  o.seed = a.seed;
  const OutputFolder folder(a.out);  // none left behind, empty, by an interrupted run
  if (a.maxPhotons < (int64_t{1} << 16)) fail("--max-photons: at least 65536");
  o.maxPhotons = a.maxPhotons;
  const ConvergenceResult r = runConvergenceStudy(
      o, [&](const ConvergenceResult& sofar) { writeConvergence(o, sofar, a.out); });
  writeConvergence(o, r, a.out);
  if (!quiet()) std::printf("wrote %s/convergence.{json,md} and the plots\n", a.out.c_str());
}

}  // namespace

void addStudyCommand(CLI::App& app) {
  CLI::App* study = app.add_subcommand("study", "Studies of the method against virtual luminaires");
  study->require_subcommand(1);
  addReconstructionStudy(study);
  auto a = std::make_shared<StudyArgs>();
  CLI::App* cmd = study->add_subcommand(
      "convergence", "Error against the view grid, per setup and prefilter (docs/RESULTS.md)");
  cmd->add_option("--out", a->out, "Output folder (convergence.json, convergence.md, plots)");
  cmd->add_option("--luminaires", a->luminaires, "Comma-separated virtual luminaires")
      ->capture_default_str();
  cmd->add_option("--setups", a->setups, "A,B")->capture_default_str();
  cmd->add_option("--prefilters", a->prefilters, "dual,box,pinhole")->capture_default_str();
  cmd->add_option("--levels", a->levels, "Views per axis, comma-separated")->capture_default_str();
  cmd->add_option("--resolution", a->resolution, "Evaluation pixels across each plane")
      ->capture_default_str();
  cmd->add_option("--gap", a->gap, "S in front of the lamp")->capture_default_str();
  cmd->add_option("--sampling-accuracy", a->samplingAccuracy,
                  "Monte Carlo / photon accuracy per view pixel")
      ->capture_default_str();
  cmd->add_option("--truth-accuracy", a->truthAccuracy, "Ground truth accuracy")
      ->capture_default_str();
  cmd->add_option("--max-cost", a->maxCost,
                  "Skip runs above this many view pixels (x64 for backward Monte Carlo)")
      ->capture_default_str();
  cmd->add_option("--max-photons", a->maxPhotons, "Forward photons per run at most")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->callback([a] { runStudy(*a); });
}

}  // namespace luxfield::cli
