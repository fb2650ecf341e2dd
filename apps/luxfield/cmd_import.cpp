// luxfield import RAYFILE --out lamp.lf.exr: a manufacturer's TM-25 ray set measured into the
// light field's basis (docs/RAYFILES.md); the rays' own binned irradiance is `project RAYFILE`.
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/acquire/rays.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {
namespace {

double meanOf3(const Color& s) { return (s[0] + s[1] + s[2]) / 3; }

struct ImportArgs {
  std::string file, out, gap, views, spacing, distance, lost = "1%", maxAngle = "80deg",
                                                        basis = "bellq";
  int windowPixels = 0;
  double raysPerCoefficient = 20;
  bool json = false;
};

RayImportOptions importOptions(const ImportArgs& a) {
  RayImportOptions o;
  if (!a.gap.empty()) o.gap = parseLength(a.gap, "--gap");
  if (o.gap < -1e-300 && !a.gap.empty()) fail("--gap: must be >= 0, got {}", a.gap);
  if (!a.views.empty()) std::tie(o.viewsX, o.viewsY) = parseCountPair(a.views, "--views");
  if (!a.spacing.empty()) o.spacing = parsePositiveLength(a.spacing, "--spacing");
  if (!a.distance.empty()) o.distance = parsePositiveLength(a.distance, "--distance");
  if (a.windowPixels < 0 || a.windowPixels > 4096)
    fail("--window-pixels: {} is outside [0, 4096]", a.windowPixels);
  o.windowPixels = a.windowPixels;
  o.lost = parseFraction(a.lost, "--lost");
  o.maxAngle = parseAngle(a.maxAngle, "--max-angle");
  if (!(a.raysPerCoefficient > 0))
    fail("--rays-per-coefficient: must be positive, got {}", a.raysPerCoefficient);
  o.raysPerCoefficient = a.raysPerCoefficient;
  o.basis = a.basis;
  makeBasisPair(o.basis);
  return o;
}

void printImport(const ImportArgs& a, const RaySet& set, const RayImportPlan& plan,
                 const RayImportOptions& o, const RayImportReport& rep) {
  const double kept = meanOf3(plan.totalFlux) * (1 - plan.backwardShare - plan.steepShare);
  const double captured = (rep.capturedFlux[0] + rep.capturedFlux[1] + rep.capturedFlux[2]) / 3;
  const double total = meanOf3(plan.totalFlux);
  const LightFieldGeometry& g = plan.geometry;
  const std::string fu = rayFluxUnit(set);
  std::printf("wrote %s: %s, %llu rays, %.6g %s\n", a.out.c_str(),
              fs::path(a.file).filename().string().c_str(),
              static_cast<unsigned long long>(set.size()), total, fu.c_str());
  std::printf("  source      %s across, front at z = %s; S at z = %s\n",
              formatLength(plan.sourceSize).c_str(), formatLength(plan.sourceZMax).c_str(),
              formatLength(g.zS).c_str());
  std::printf(
      "  views       %d x %d, %s apart; M %s beyond S, windows %d x %d pixels of %s (slopes to "
      "+-%.3g x +-%.3g)\n",
      g.Nu, g.Nv, formatLength(g.du).c_str(), formatLength(g.d).c_str(), g.W, g.H,
      formatLength(g.ds).c_str(), plan.slopeX, plan.slopeY);
  std::printf(
      "  flux        captured %.6g %s of %.6g (%.2f %%): backward %.3g %%, beyond %.3g deg %.3g "
      "%%, outside the "
      "views and windows %.3g %%\n",
      captured, fu.c_str(), total, 100 * captured / total, 100 * plan.backwardShare,
      o.maxAngle * 180 / 3.14159265358979323846, 100 * plan.steepShare,
      100 * (1 - captured / kept));
  std::printf(
      "  noise       %.3g rays per coefficient; %.3g %% relative per view pixel (the rays' own)\n",
      plan.raysPerCoefficient, 100 * rep.relativeNoise);
  std::printf(
      "  header      luminous flux %.6g lm, radiant flux %.6g W (kept in the light field's "
      "provenance); %.1f s\n",
      set.header.luminousFlux, set.header.radiantFlux, rep.seconds);
}

void runImport(const ImportArgs& a) {
  checkNotAnInput(a.out, {a.file});
  checkLightFieldOutput(a.out);
  if (inputKind(a.file) != InputKind::RayFile) fail("import: {} is not a TM-25 ray file", a.file);
  const RaySet set = readTm25(a.file);
  const RayList rays = set.rayList();
  const RayImportOptions o = importOptions(a);
  const RayImportPlan plan = planRayImport(rays, o);
  const std::string unit = rayFluxUnit(set) + "/m^2";
  RayImportReport rep;
  const LightField lf = withContext(a.file, [&] {
    return importRays(
        rays, plan, o, unit,
        fmt::format("{} imported from the TM-25 ray file {} ({} rays)",
                    set.header.description[0].empty() ? "ray set" : set.header.description[0],
                    fs::path(a.file).filename().string(), set.size()),
        rayFileProvenance(a.file, set), &rep);
  });
  writeLightField(a.out, lf);
  const double kept = meanOf3(plan.totalFlux) * (1 - plan.backwardShare - plan.steepShare);
  const double captured = (rep.capturedFlux[0] + rep.capturedFlux[1] + rep.capturedFlux[2]) / 3;
  const double total = meanOf3(plan.totalFlux);
  if (a.json) {
    nlohmann::json j = lf.info().provenance;
    j["out"] = a.out;
    j["capturedShare"] = captured / total;
    j["outsideShare"] = 1 - captured / kept;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  if (quiet()) return;
  printImport(a, set, plan, o, rep);
}

}  // namespace

void addImportCommand(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Measure a TM-25 ray file into a light field (docs/RAYFILES.md)");
  cmd->add_option("file", a->file, "TM-25 ray file (.tm25, .TM25RAY, .ray; recognised by content)")
      ->required();
  cmd->add_option("--out", a->out, "Light field file (.lf.exr)")->required();
  cmd->add_option("--gap", a->gap,
                  "S beyond the rays' start box (default 5 % of the source's size)");
  cmd->add_option("--views", a->views, "View grid NxM (default from the ray count)");
  cmd->add_option("--spacing", a->spacing, "Grid step on S (default from the ray count)");
  cmd->add_option("--distance", a->distance,
                  "M beyond S (default: a window pixel is one grid step)");
  cmd->add_option("--window-pixels", a->windowPixels,
                  "Window pixels across the slopes (default from the ray count)");
  cmd->add_option("--lost", a->lost,
                  "Share of the flux the window may leave out in the slopes' tails")
      ->capture_default_str();
  cmd->add_option("--max-angle", a->maxAngle, "Steeper rays (from the +z axis) are left out")
      ->capture_default_str();
  cmd->add_option("--rays-per-coefficient", a->raysPerCoefficient,
                  "The automatic grid: rays per coefficient (fewer: a finer, noisier grid)")
      ->capture_default_str();
  cmd->add_option("--basis", a->basis, "Reconstruction basis")->capture_default_str();
  cmd->add_flag("--json", a->json, "Print the import's figures as JSON");
  cmd->callback([a] { runImport(*a); });
}

}  // namespace luxfield::cli
