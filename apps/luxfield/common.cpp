#include <algorithm>
#include <map>
#include <vector>

#include "commands.h"
#include "luxfield/image/plot.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"

namespace luxfield::cli {

void addDualOptions(CLI::App* cmd, DualOptions& o) {
  cmd->add_option("--dual-support", o.halfWidth,
                  "Half-width of the dual's support in grid steps (bellq: 2)");
  cmd->add_option("--dual-degree", o.degree, "Polynomial degree of the dual's pieces");
  cmd->add_option("--dual-continuity", o.continuity,
                  "Continuity C^k of the dual (-1: jumps allowed)");
  cmd->add_option("--dual-knots", o.knotsPerUnit, "Knots per grid step of the dual's pieces");
  cmd->add_option("--dual-criterion", o.criterion,
                  "Which dual to pick among all biorthogonal ones: min-norm, smooth, smoothest");
  cmd->add_flag("--no-partition-of-unity", o.noPartitionOfUnity,
                "Drop the condition sum_k phiDual(x-k) = 1 (for comparison only: the flux of a "
                "narrow beam then depends on where it crosses the grid)");
}

DualSpec resolveDualSpec(const Basis1D& basis, const DualOptions& o) {
  DualSpec s = basis.defaultDualSpec();
  if (o.halfWidth) s.halfWidth = *o.halfWidth;
  if (o.degree) s.degree = *o.degree;
  if (o.continuity) s.continuity = *o.continuity;
  if (o.knotsPerUnit) s.knotsPerUnit = *o.knotsPerUnit;
  if (o.criterion) s.criterion = parseDualCriterion(*o.criterion);
  if (o.noPartitionOfUnity) s.partitionOfUnity = false;
  return s;
}

BasisPair makeBasisPairFromOptions(const std::string& name, const DualOptions& o) {
  Basis1D primal = makeBasis(name);
  const DualSpec spec = resolveDualSpec(primal, o);
  DualSolution dual = solveDual(primal, spec);
  return BasisPair{std::move(primal), std::move(dual)};
}

nlohmann::json LuminaireOptions::params() const {
  nlohmann::json j = nlohmann::json::object();
  for (const std::string& kv : keyValues) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) fail("--param: '{}' is not key=value", kv);
    j[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  auto set = [&](const char* key, const std::string& v) {
    if (!v.empty()) j[key] = v;
  };
  set("focal-length", focalLength);
  set("aperture", aperture);
  set("slide-width", slideWidth);
  set("focus", focus);
  set("slide", slide);
  set("focus-offset", focusOffset);
  if (radiance) j["radiance"] = *radiance;
  return j;
}

bool LuminaireOptions::anyModelOption() const {
  return !keyValues.empty() || !focalLength.empty() || !aperture.empty() || !slideWidth.empty() ||
         !focus.empty() || !slide.empty() || !focusOffset.empty() || radiance.has_value();
}

void addLuminaireOptions(CLI::App* cmd, LuminaireOptions& o, const std::string& nameHelp) {
  cmd->add_option("--luminaire", o.name, nameHelp);
  cmd->add_option("--param", o.keyValues,
                  "Model parameter key=value (repeatable; docs/LUMINAIRES.md)");
  cmd->add_option("--focal-length", o.focalLength, "slide-projector: lens focal length (59mm)");
  cmd->add_option("--aperture", o.aperture, "slide-projector: aperture diameter (50mm)");
  cmd->add_option("--slide-width", o.slideWidth, "slide-projector: slide width (36mm)");
  cmd->add_option("--focus", o.focus, "slide-projector: focus distance (1m)");
  cmd->add_option("--radiance", o.radiance, "slide-projector / models: radiance scale (1)");
  cmd->add_option("--slide", o.slide, "slide-projector: slide image (PNG, sRGB)");
  cmd->add_option("--focus-offset", o.focusOffset,
                  "maglite: filament offset from the reflector focus (0.8mm)");
}

void writeBasisPlot(const BasisPair& pair, const std::string& path) {
  const auto [d0, d1] = pair.dual.phiDual.support();
  const double lo = std::min(d0, pair.primal.support().first) - 0.25;
  const double hi = std::max(d1, pair.primal.support().second) + 0.25;
  PlotSeries primal, dual;
  primal.label = "reconstruction phi (" + pair.primal.name() + ")";
  primal.rgb = 0x1f77b4;
  dual.label = "dual phi~ (measurement filter)";
  dual.rgb = 0xd62728;
  constexpr int kSamples = 2001;
  for (int i = 0; i < kSamples; ++i) {
    const double x = lo + (hi - lo) * i / (kSamples - 1);
    primal.x.push_back(x);
    primal.y.push_back(pair.primal(x));
    dual.x.push_back(x);
    dual.y.push_back(pair.dual.phiDual(x));
  }
  Plot plot;
  plot.title = "Basis '" + pair.primal.name() + "' and its dual (" +
               toString(pair.dual.spec.criterion) + " criterion)";
  plot.xLabel = "position x (grid steps: one step = filter spacing on S)";
  plot.yLabel = "phi(x), phi~(x)";
  plot.series = {primal, dual};
  writePlot(path, plot);
}

std::string flagOf(const std::string& parameter) {
  static const std::map<std::string, std::string> kSpelledOtherwise = {
      {"max samples per pixel", "--max-samples"},
      {"median filter", "--median"},
      {"lost share", "--lost"},
      {"capture folder", "--write-capture"},
      {"camera resolution", "--camera-res"},
      {"plane resolution", "--res"},
      {"direct mode", "--direct"},
      {"angular resolution", "--resolution"},
      {"reconstruction method", "--method"},
      {"cell sampling", "--cell"},
      {"table layout", "--layout"},
      {"reference folder", "--write-reference"},
      {"camera channels", "--capture-grey"},
      {"tone curve", "--tone"}};
  if (const auto it = kSpelledOtherwise.find(parameter); it != kSpelledOtherwise.end())
    return it->second;
  std::string flag = "--" + parameter;
  std::replace(flag.begin(), flag.end(), ' ', '-');
  return flag;
}

FieldReconstruction parseReconstructionOption(const std::string& text, bool emits) {
  const FieldReconstruction r = parseFieldReconstruction(text);
  if (emits && r == FieldReconstruction::Signed)
    failParameter("reconstruction",
                  "'signed' has negative radiance, which photons and rays cannot carry; use "
                  "nonnegative (the default) or clamped (the paper's)");
  return r;
}

OutputFolder::OutputFolder(const std::filesystem::path& dir)
    : dir_(dir), created_(!std::filesystem::exists(dir)) {
  ensureOutputDirectory(dir);
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (created_ && std::filesystem::is_directory(dir_, ec) && std::filesystem::is_empty(dir_, ec))
    std::filesystem::remove(dir_, ec);
}

}  // namespace luxfield::cli
