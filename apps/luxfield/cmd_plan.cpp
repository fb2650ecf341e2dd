// luxfield plan: the measurement that reaches a target accuracy on the planes a user cares about,
// what it costs, and (--verify, for a virtual luminaire) whether it does.
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/acquire/plan.h"
#include "luxfield/basis/dual.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/luminaire/luminaire.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {

// "3%" -> 0.03, "0.03" -> 0.03.
double parseFraction(const std::string& text, const std::string& what) {
  if (!text.empty() && text.back() == '%')
    return parseNumber(text.substr(0, text.size() - 1), what) / 100;
  return parseNumber(text, what);
}

std::string mm(double metres) { return fmt::format("{:.9g}mm", metres * 1e3); }

std::vector<std::string> simulateCommandLine(const std::string& luminaire,
                                             const nlohmann::json& params,
                                             const SimulationSpec& s) {
  const LightFieldGeometry& g = s.geometry;
  const BasisPair pair = makeBasisPair(s.basis);
  const double width = g.du * pair.dualWidthInSteps();
  std::vector<std::string> a = {"luxfield", "simulate", "--luminaire", luminaire};
  for (const auto& [k, v] : params.items()) {
    a.push_back("--param");
    a.push_back(k + "=" + (v.is_string() ? v.get<std::string>() : v.dump()));
  }
  const bool b = s.setup == Setup::B;
  for (const std::string& x : {std::string("--setup"),
                               toString(s.setup),
                               std::string("--views"),
                               fmt::format("{}x{}", g.Nu, g.Nv),
                               std::string("--dual-width"),
                               mm(width),
                               std::string("--gap"),
                               mm(g.zS),
                               std::string(b ? "--screen-distance" : "--sensor-distance"),
                               mm(g.d),
                               std::string(b ? "--screen" : "--sensor"),
                               fmt::format("{}x{}", mm(g.W * g.ds), mm(g.H * g.dt)),
                               std::string(b ? "--screen-res" : "--sensor-res"),
                               fmt::format("{}x{}", g.W, g.H),
                               std::string("--basis"),
                               s.basis,
                               std::string("--prefilter"),
                               toString(s.prefilter),
                               std::string("--integrator"),
                               toString(s.integrator),
                               std::string("--accuracy"),
                               fmt::format("{:.6g}", s.accuracy),
                               std::string("--seed"),
                               std::to_string(s.seed)})
    a.push_back(x);
  if (s.integrator == Integrator::Forward) {
    a.push_back("--max-photons");
    a.push_back(std::to_string(s.maxPhotons));
  }
  return a;
}

namespace {

struct PlanArgs {
  LuminaireOptions lum;
  std::string beam, accuracy = "3%", distances, setup = "auto", basis = "bellq", prefilter = "dual",
                    gap = "20mm";
  std::string sensorDistance = "35mm", verifyOut;
  int resolution = 300, maxViews = 65, exposures = 3, pilots = 2;
  double secondsPerPhoto = 20;
  uint64_t seed = 1;
  bool json = false, verify = false;
};

std::string duration(double s) {
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.0f} min", s / 60);
  return fmt::format("{:.1f} h", s / 3600);
}
std::string bytes(double b) {
  if (b < 1e6) return fmt::format("{:.0f} kB", b / 1e3);
  if (b < 1e9) return fmt::format("{:.0f} MB", b / 1e6);
  return fmt::format("{:.1f} GB", b / 1e9);
}

// The request the flags describe, checked.
PlanRequest planRequestFromArgs(const PlanArgs& a) {
  PlanRequest req;
  req.accuracy = parseFraction(a.accuracy, "--accuracy");
  if (!a.distances.empty()) {
    const size_t dots = a.distances.find("..");
    if (dots == std::string::npos)
      fail("--distances: '{}' is not NEAR..FAR (e.g. 250mm..1m)", a.distances);
    req.zNear = parsePositiveLength(a.distances.substr(0, dots), "--distances");
    req.zFar = parsePositiveLength(a.distances.substr(dots + 2), "--distances");
  }
  req.resX = a.resolution;
  if (a.resolution < 8 || a.resolution > 4096)
    fail("--resolution: {} is outside [8, 4096]", a.resolution);
  req.setup = a.setup;
  req.basis = a.basis;
  req.prefilter = parsePrefilter(a.prefilter);
  makeBasisPair(req.basis);
  req.gap = parsePositiveLength(a.gap, "--gap");
  req.sensorDistance = parsePositiveLength(a.sensorDistance, "--sensor-distance");
  req.maxViews = a.maxViews;
  if (a.exposures < 1 || a.exposures > 24) fail("--exposures: {} is outside [1, 24]", a.exposures);
  req.exposures = a.exposures;
  if (!(a.secondsPerPhoto >= 0)) fail("--seconds-per-photo: must be >= 0");
  req.secondsPerPhoto = a.secondsPerPhoto;
  req.seed = a.seed;
  if (a.pilots < 0 || a.pilots > 5) fail("--pilots: {} is outside [0, 5]", a.pilots);
  req.pilots = a.pilots;
  return req;
}

// The lamp: a virtual luminaire, or a cone beam of the given aperture and angle (a lamp without a
// model); `params` gets the model's parameters.
std::unique_ptr<Luminaire> planLuminaire(const PlanArgs& a, nlohmann::json& params) {
  std::unique_ptr<Luminaire> lum;
  if (!a.lum.name.empty()) {
    if (!a.beam.empty())
      fail("plan: --beam describes a lamp without a model; with --luminaire the model says it");
    params = a.lum.params();
    lum = makeLuminaire(a.lum.name, params);
  } else {
    if (a.lum.aperture.empty() || a.beam.empty())
      fail(
          "plan: --luminaire NAME, or --aperture LENGTH and --beam ANGLE (a lamp without a model)");
    if (a.lum.anyModelOption() &&
        (a.lum.keyValues.size() || !a.lum.focalLength.empty() || !a.lum.slide.empty()))
      fail("plan: model options need --luminaire");
    lum = makeConeBeam(parsePositiveLength(a.lum.aperture, "--aperture"),
                       parseAngle(a.beam, "--beam"));
  }
  return lum;
}

// The pilots and what the plan predicts, with what decided it.
void printPrediction(const Plan& plan) {
  const PlanOption& o = plan.chosen;
  for (const PilotRun& r : plan.pilots)
    std::printf(
        "  pilot (ideal filter, no sensor noise; %d views %s apart, %.0f s): predicted %.3g %% "
        "far, %.3g %% "
        "near; simulated %.3g %% far, %.3g %% near\n",
        r.views, formatLength(r.du).c_str(), r.seconds, 100 * r.predicted[0], 100 * r.predicted[1],
        100 * r.measured[0], 100 * r.measured[1]);
  if (plan.pilots.empty())
    std::printf(
        "  predicted by the blur model: %.3g %% far, %.3g %% near (its share: 70 %% of the "
        "target)\n",
        100 * o.predicted[0], 100 * o.predicted[1]);
  else
    std::printf("  predicted: %.3g %% far, %.3g %% near (%s; its share: 90 %% of the target)\n",
                100 * o.predicted[0], 100 * o.predicted[1],
                plan.pilotConfirmed ? "confirmed by the last pilot"
                                    : "the blur model corrected by the last pilot, not simulated "
                                      "again: --verify checks it");
}

void printPlan(const Plan& plan, const PlanRequest& req, const nlohmann::json& j,
               const std::optional<ErrorBudget>& budget, bool met) {
  const PlanOption& o = plan.chosen;
  const LightFieldGeometry& g = o.spec.geometry;
  std::printf(
      "plan for %s: %.3g %% relative RMSE of the luminance on %s (%d x %d px) and %s (%d x %d "
      "px)\n",
      plan.luminaire.c_str(), 100 * req.accuracy,
      formatLength(plan.planes[1].plane.distance).c_str(), plan.planes[1].plane.resX,
      plan.planes[1].plane.resY, formatLength(plan.planes[0].plane.distance).c_str(),
      plan.planes[0].plane.resX, plan.planes[0].plane.resY);
  std::printf("  beam on S: %s to %s x %s to %s; slopes %.3g to %.3g x %.3g to %.3g\n",
              formatLength(plan.beam.uMin).c_str(), formatLength(plan.beam.uMax).c_str(),
              formatLength(plan.beam.vMin).c_str(), formatLength(plan.beam.vMax).c_str(),
              plan.beam.sxMin, plan.beam.sxMax, plan.beam.syMin, plan.beam.syMax);
  for (const PlanOption& c : plan.considered)
    std::printf("  setup %s: %s\n", toString(c.setup).c_str(),
                c.feasible
                    ? fmt::format("{} x {} views, predicted {:.3g} % / {:.3g} %, {} photographs",
                                  c.spec.geometry.Nu, c.spec.geometry.Nv, 100 * c.predicted[0],
                                  100 * c.predicted[1], c.photographs)
                          .c_str()
                    : c.reason.c_str());
  std::printf(
      "recommended: setup %s, %d x %d views %s apart (dual width %s), S %s in front, %s %s behind "
      "S: "
      "%s x %s at %d x %d pixels of %s\n",
      toString(o.setup).c_str(), g.Nu, g.Nv, formatLength(g.du).c_str(),
      formatLength(g.du * makeBasisPair(req.basis).dualWidthInSteps()).c_str(),
      formatLength(g.zS).c_str(), o.setup == Setup::B ? "screen" : "sensor",
      formatLength(g.d).c_str(), formatLength(g.W * g.ds).c_str(), formatLength(g.H * g.dt).c_str(),
      g.W, g.H, formatLength(g.ds).c_str());
  printPrediction(plan);
  std::printf(
      "  cost: %d photographs (%d views x %d slides x %d exposures), light field %s, photographs "
      "%s; "
      "acquisition about %s at %g s per photograph, processing about %s, simulation about %s\n",
      o.photographs, g.Nu * g.Nv, req.prefilter == Prefilter::Dual ? 2 : 1, req.exposures,
      bytes(o.lightFieldBytes).c_str(), bytes(o.cameraBytes).c_str(),
      duration(o.acquisitionSeconds).c_str(), req.secondsPerPhoto,
      duration(o.processingSeconds).c_str(), duration(o.simulationSeconds).c_str());
  if (j.contains("simulate")) {
    std::string line;
    for (const auto& x : j["simulate"]) line += (line.empty() ? "" : " ") + x.get<std::string>();
    std::printf("  %s --out FILE\n", line.c_str());
  }
  if (budget) {
    printBudget(*budget);
    std::printf("verified: %s\n",
                met ? "the target is met on every plane" : "the target is NOT met");
  }
}

void runPlan(const PlanArgs& a) {
  const PlanRequest req = planRequestFromArgs(a);
  nlohmann::json params = nlohmann::json::object();
  const std::unique_ptr<Luminaire> lum = planLuminaire(a, params);
  if (a.verify && a.lum.name.empty())
    fail("plan --verify: needs a virtual luminaire (--luminaire NAME) to check against");
  if (!a.verifyOut.empty()) checkLightFieldOutput(a.verifyOut);
  const Plan plan = planMeasurement(*lum, req);
  const PlanOption& o = plan.chosen;
  nlohmann::json j = plan.toJson();
  if (!a.lum.name.empty()) j["simulate"] = simulateCommandLine(a.lum.name, params, o.spec);

  std::optional<ErrorBudget> budget;
  bool met = false;
  if (a.verify) {
    SimulationReport report;
    const LightField lf = simulate(*lum, o.spec, &report);
    budget = errorBudget(*lum, o.spec, lf, plan.planes);
    met = true;
    for (const PlaneBudget& p : budget->planes) met = met && p.total <= req.accuracy;
    j["verify"] = budget->toJson();
    j["verify"]["met"] = met;
    if (!a.verifyOut.empty()) writeLightField(a.verifyOut, lf);
  }
  if (a.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else if (!quiet()) {
    printPlan(plan, req, j, budget, met);
  }
  if (a.verify && !met)
    fail("plan --verify: the planned measurement missed {:.3g} %", 100 * req.accuracy);
}

}  // namespace

void addPlanCommand(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan a measurement that reaches a target accuracy (docs/ACCURACY.md)");
  addLuminaireOptions(
      cmd, a->lum,
      "Virtual luminaire to plan for (or --aperture and --beam for a lamp without a model)");
  cmd->add_option("--beam", a->beam, "Without --luminaire: the beam's full angle (e.g. 20deg)");
  cmd->add_option("--accuracy", a->accuracy, "Target relative RMSE of the luminance (3% or 0.03)")
      ->capture_default_str();
  cmd->add_option("--distances", a->distances,
                  "NEAR..FAR planes from the front (default: the far plane and a quarter)");
  cmd->add_option("--resolution", a->resolution, "Evaluation pixels across the far plane")
      ->capture_default_str();
  cmd->add_option("--setup", a->setup, "auto, A or B")->capture_default_str();
  cmd->add_option("--basis", a->basis, "Reconstruction basis")->capture_default_str();
  cmd->add_option("--prefilter", a->prefilter, "dual, box or pinhole")->capture_default_str();
  cmd->add_option("--gap", a->gap, "S in front of the lamp's front plane")->capture_default_str();
  cmd->add_option("--sensor-distance", a->sensorDistance, "Setup A: sensor behind S")
      ->capture_default_str();
  cmd->add_option("--max-views", a->maxViews, "Most views per axis")->capture_default_str();
  cmd->add_option("--exposures", a->exposures, "Bracketed exposures per slide")
      ->capture_default_str();
  cmd->add_option("--seconds-per-photo", a->secondsPerPhoto, "Acquisition time per photograph")
      ->capture_default_str();
  cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
  cmd->add_option("--pilots", a->pilots,
                  "Pilot simulations that check and correct the blur model (0: the blur model "
                  "alone, about a minute: its own truths)")
      ->capture_default_str();
  cmd->add_flag("--json", a->json, "Print as JSON, with the simulate command line");
  cmd->add_flag("--verify", a->verify,
                "Run the planned simulation and its error budget; exit 1 if the target is missed");
  cmd->add_option("--verify-out", a->verifyOut, "--verify: keep the light field");
  cmd->callback([a] { runPlan(*a); });
}

}  // namespace luxfield::cli
