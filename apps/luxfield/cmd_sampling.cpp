// luxfield sampler FILE; luxfield rays FILE --count N --out rays.tm25; luxfield ies FILE --out
// lamp.ies; and the summaries of ray files and IES files for `luxfield info`.
#include <cmath>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/photometry/eulumdat.h"
#include "luxfield/photometry/export.h"
#include "luxfield/photometry/polar_diagram.h"
#include "luxfield/photometry/summary.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/rng.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {

namespace {

struct SamplerArgs {
  std::string file, table, lookup = "alias", cell = "exact", layout = "views", storage = "auto";
  std::string reconstruction = "nonnegative";
  bool noCache = false, rebuild = false;
  uint64_t photons = 200000, seed = 1;  // sampler: photons for the power statistics
};

fs::path tablePath(const SamplerArgs& a) {
  return a.table.empty() ? defaultTablePath(a.file) : fs::path(a.table);
}

SamplerOptions samplerOptions(const SamplerArgs& a) {
  return {parseLookup(a.lookup), parseCellSampling(a.cell), parseTableLayout(a.layout)};
}

LightField readSamplerLightField(const SamplerArgs& a) {
  return readLightField(a.file, parseStorageKind(a.storage),
                        parseReconstructionOption(a.reconstruction, true));
}

// The table of the light field: cached beside it unless --no-cache.
EmissionSampler openSampler(const LightField& lf, const SamplerArgs& a) {
  const SamplerOptions o = samplerOptions(a);
  if (a.noCache) return EmissionSampler(lf, o);
  // The table is a cache: it may replace only a table (or nothing), never another file.
  checkNotAnInput(tablePath(a), {a.file}, "table");
  // A table asked for by name must be writable where it is named (the default one beside the
  // light field is a cache: where it cannot be written, the table is built in memory).
  if (!a.table.empty()) {
    try {
      checkOutputFile(a.table);
    } catch (const Error& e) {
      fail("--table: {}", e.what());
    }
  }
  if (fs::exists(tablePath(a)) && !isEmissionTableFile(tablePath(a)))
    fail("--table: {} exists and is not a luxfield emission table; it is not replaced",
         tablePath(a).string());
  if (a.rebuild && fs::exists(tablePath(a))) {
    EmissionSampler s(lf, o);
    s.save(tablePath(a));
    if (!quiet())
      std::printf("emission table rebuilt in %.3f s, saved %s\n", s.buildSeconds(),
                  tablePath(a).string().c_str());
    return s;
  }
  std::string status;
  EmissionSampler s = EmissionSampler::open(lf, tablePath(a), o, &status);
  if (!quiet()) std::printf("%s\n", status.c_str());
  return s;
}

void addSamplerOptions(CLI::App* cmd, SamplerArgs& a) {
  cmd->add_option(
         "--lookup", a.lookup,
         "Table lookup: alias (Walker/Vose), inverted (the paper's pre-inverted CDF) or binary")
      ->capture_default_str();
  cmd->add_option("--cell", a.cell,
                  "Inside a cell: exact (mixture of basis functions, equal-power photons) or "
                  "uniform (the paper)")
      ->capture_default_str();
  cmd->add_option("--layout", a.layout,
                  "Table layout for exact cell sampling: views (compact, photons in batches) or "
                  "cells (the paper's 4D cell table)")
      ->capture_default_str();
  cmd->add_option("--storage", a.storage,
                  "Coefficients in memory: float32, half, rgbe, or auto (the most compact within "
                  "0.1 % of the peak: half)")
      ->capture_default_str();
  cmd->add_option("--table", a.table,
                  "Emission table file (default: FILE.sampler beside the light field)");
  cmd->add_option("--reconstruction", a.reconstruction,
                  std::string(kReconstructionHelp) + "; photons need nonnegative or clamped")
      ->capture_default_str();
  cmd->add_flag("--no-cache", a.noCache, "Build the table in memory only");
}

void runSampler(const SamplerArgs& a) {
  const LightField lf = readSamplerLightField(a);
  const EmissionSampler s = openSampler(lf, a);
  if (quiet()) return;
  const LightFieldGeometry& g = lf.geometry();
  std::printf(
      "%s: %d x %d S intervals x global M %d x %d: %zu cells stored, %.1f MiB (%s lookup)\n",
      a.file.c_str(), s.intervalsU(), s.intervalsV(), g.globalWidth(), g.globalHeight(),
      s.cellCount(), static_cast<double>(s.memoryBytes()) / (1 << 20), a.lookup.c_str());
  const auto flux = lf.totalFlux();
  std::printf("  proposal flux %.6g (Eq. 10 flux %.6g %.6g %.6g)\n", s.proposalFlux(), flux[0],
              flux[1], flux[2]);
  if (s.fluxScale() == Color{1, 1, 1})
    std::printf("  %s coefficients: photons carry the Eq. 10 flux as they are\n",
                toString(lf.info().coefficients).c_str());
  else
    std::printf(
        "  clamped reconstruction's flux %.6g %.6g %.6g: photon powers scaled by %.6g %.6g %.6g to "
        "carry the "
        "Eq. 10 flux\n",
        s.clampedFlux()[0], s.clampedFlux()[1], s.clampedFlux()[2], s.fluxScale()[0],
        s.fluxScale()[1], s.fluxScale()[2]);
  // Negative coefficients and how far photon powers spread (1 for all photons when there are none).
  size_t negative = 0, total = 0;
  for (int n = 0; n < g.Nv; ++n)
    for (int m = 0; m < g.Nu; ++m)
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) {
          const Color e = lf.E(m, n, k, j);
          negative += (e.r < 0) + (e.g < 0) + (e.b < 0);
          total += 3;
        }
  if (a.photons == 0) return;
  Rng rng(a.seed);
  double mean = 0, m2 = 0, maxPower = 0;  // Welford
  uint64_t zero = 0;
  for (uint64_t i = 0; i < a.photons; ++i) {
    const EmissionSample e = s.sample({rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()});
    const double p = (e.power[0] + e.power[1] + e.power[2]) / 3;
    const double delta = p - mean;
    mean += delta / static_cast<double>(i + 1);
    m2 += delta * (p - mean);
    maxPower = std::max(maxPower, p);
    zero += p == 0;
  }
  const double n = static_cast<double>(a.photons), sd = std::sqrt(m2 / n);
  const double sum = mean * n, sum2 = n * (m2 / n + mean * mean);
  std::printf(
      "  %.3g %% of the coefficients are negative; over %llu photons (%s cells): power sd / mean "
      "%.4g, "
      "max / mean %.4g, %.3g %% with zero power, efficiency %.4g\n",
      100.0 * static_cast<double>(negative) / static_cast<double>(total),
      static_cast<unsigned long long>(a.photons), a.cell.c_str(), mean > 0 ? sd / mean : 0.0,
      mean > 0 ? maxPower / mean : 0.0, 100.0 * static_cast<double>(zero) / n,
      sum2 > 0 ? sum * sum / (n * sum2) : 0.0);
}

struct RaysArgs {
  SamplerArgs sampler;
  std::string out;
  uint64_t count = 1000000, seed = 1;
};

void runRays(const RaysArgs& a) {
  checkOutputFile(a.out);
  checkNotAnInput(a.out, {a.sampler.file, tablePath(a.sampler)});
  if (!isRayFileExtension(a.out)) fail("--out: {} must end in .tm25, .tm25ray or .ray", a.out);
  const LightField lf = readSamplerLightField(a.sampler);
  const EmissionSampler s = openSampler(lf, a.sampler);
  const RaySet rays = emitRays(s, {.count = a.count, .seed = a.seed, .source = a.sampler.file});
  writeTm25(a.out, rays);
  if (!quiet())
    std::printf("wrote %s: %llu rays starting on S (z = %s), radiant flux %.6g in total\n",
                a.out.c_str(), static_cast<unsigned long long>(rays.size()),
                formatLength(lf.geometry().zS).c_str(), rays.totalFlux());
}

struct IesArgs {
  SamplerArgs sampler;
  std::string out, resolution = "1deg", luminousFlux, format;
  std::string polar;  // also the polar diagram (.svg or .png)
  uint64_t rays = 16000000, seed = 1;
};

// The output's format: --format, else the extension (.ies or .ldt).
std::string farFieldFormat(const IesArgs& a) {
  const std::string ext = lowerExtension(a.out);
  const std::string format = !a.format.empty() ? a.format : ext == ".ldt" ? "ldt" : "ies";
  if (format != "ies" && format != "ldt") fail("--format: ies or ldt, got '{}'", a.format);
  if (ext != "." + format) fail("--out: {} must end in .{} (the format written)", a.out, format);
  return format;
}

// The far field as EULUMDAT; a light field's luminous area is S's extent, where the light leaves.
void writeLdtOf(const std::string& out, const IesProfile& p, const LightField* lf,
                const std::string& source) {
  EulumdatFile f = eulumdatFromProfile(p);
  if (lf) {
    const LightFieldGeometry& g = lf->geometry();
    f.areaLength = f.length = 1000 * g.Nu * g.du;
    f.areaWidth = f.width = 1000 * g.Nv * g.dv;
    if (f.luminaireName.empty()) f.luminaireName = lf->info().description;
  }
  if (f.luminaireName.empty()) f.luminaireName = source;
  writeEulumdat(out, f);
  if (!quiet())
    std::printf(
        "wrote %s: EULUMDAT, symmetry Isym %d, %d C planes (%d stored) x %d gamma angles, "
        "zonal flux %.6g lm, light output ratio %.2f %%, downward %.2f %%\n",
        out.c_str(), f.symmetry, f.planes, f.storedPlanes(), f.intensities, p.totalFlux(),
        f.lightOutputRatio, f.downwardFraction);
}

// --polar: the far field's polar diagram, titled by the file it came from.
void writeIesPolar(const IesArgs& a, const IesProfile& p, double lampFlux) {
  writePolarDiagram(a.polar, p, fs::path(a.sampler.file).filename().string(), lampFlux);
  if (!quiet()) std::printf("wrote %s: polar diagram (cd/klm)\n", a.polar.c_str());
}

void runIes(const IesArgs& a) {
  checkOutputFile(a.out);
  const std::string format = farFieldFormat(a);
  if (!a.polar.empty()) {
    checkOutputFile(a.polar);
    const std::string ext = lowerExtension(a.polar);
    // Never --out itself: that ends in .ies or .ldt.
    if (ext != ".svg" && ext != ".png") fail("--polar: {} must end in .svg or .png", a.polar);
  }
  const InputKind kind = inputKind(a.sampler.file);
  const bool rayFile = kind == InputKind::RayFile;
  const bool photometric = kind == InputKind::Ies || kind == InputKind::Eulumdat;
  checkNotAnInput(a.out, {a.sampler.file, tablePath(a.sampler)});
  std::optional<LightField> lf;
  std::optional<EmissionSampler> s;
  if (!rayFile && !photometric) {
    lf.emplace(readSamplerLightField(a.sampler));
    s.emplace(openSampler(*lf, a.sampler));
  }
  FarFieldSpec spec;
  spec.resolutionDeg = parseAngle(a.resolution, "--resolution") * 180 / kPi;
  spec.rays = a.rays;
  spec.seed = a.seed;
  spec.source = fs::path(a.sampler.file).filename().string();
  if (!a.luminousFlux.empty()) {
    if (photometric) fail("--luminous-flux: an IES or EULUMDAT input keeps its own photometry");
    spec.luminousFlux = parseQuantity(a.luminousFlux, "lm", "--luminous-flux");
    if (!(spec.luminousFlux > 0)) fail("--luminous-flux: must be positive, got {}", a.luminousFlux);
  }
  // A photometric file is converted as it is; a ray file's own far field: its rays binned by
  // direction; a light field's: its photons.
  const IesProfile p = photometric ? readFarField(a.sampler.file)
                       : rayFile   ? farFieldIesOfRays(readTm25(a.sampler.file), spec)
                                   : farFieldIes(*s, spec);
  if (!a.polar.empty()) writeIesPolar(a, p, p.lampFlux());
  if (format == "ldt") return writeLdtOf(a.out, p, lf ? &*lf : nullptr, spec.source);
  writeIes(a.out, p);
  if (!quiet())
    std::printf(
        "wrote %s: type C, %zu x %zu angles, zonal flux %.6g lm, luminous opening %s x %s\n",
        a.out.c_str(), p.vertical.size(), p.horizontal.size(), p.totalFlux(),
        formatLength(p.length).c_str(), formatLength(p.width).c_str());
}

}  // namespace

void printRaysInfo(const std::string& file, bool json) {
  const RaySet rays = readTm25(file);
  const Tm25Header& h = rays.header;
  Vec3 lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  for (size_t i = 0; i < rays.size(); ++i) {
    const Vec3 p = rays.position(i);
    lo = Vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
    hi = Vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
  }
  nlohmann::json j = {{"file", file},
                      {"format", "IES TM-25-13"},
                      {"rays", h.rayCount},
                      {"itemsPerRay", h.itemsPerRay()},
                      {"creationMethod", h.creationMethod == 0   ? "simulation"
                                         : h.creationMethod == 1 ? "measurement"
                                                                 : "other"},
                      {"date", h.dateTime},
                      {"radiantFluxHeader", h.radiantFlux},
                      {"luminousFluxHeader", h.luminousFlux},
                      {"fluxOfRays", rays.totalFlux()},
                      {"fluxUnit", h.radiantFluxFlag ? "W" : "lm"},
                      {"name", h.description[0]},
                      {"creator", h.description[3]},
                      {"text", h.additionalText},
                      {"boundsMetres", {{lo.x, lo.y, lo.z}, {hi.x, hi.y, hi.z}}}};
  // The rays' own far field (ies RAYFILE); flux and zones summed from the rays.
  double binDegrees = 0;
  const PhotometricSummary summary = photometricSummaryOfRays(rays, &binDegrees);
  j["photometry"] = summary.toJson();
  j["photometry"]["binDegrees"] = binDegrees;
  if (json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%s: TM-25-13 ray file, %llu rays (%s)\n", file.c_str(),
              static_cast<unsigned long long>(h.rayCount),
              j["creationMethod"].get<std::string>().c_str());
  if (!h.description[0].empty()) std::printf("  %s\n", h.description[0].c_str());
  std::printf("  flux        %.6g %s (header says %.6g)\n", rays.totalFlux(),
              h.radiantFluxFlag ? "W" : "lm", h.radiantFluxFlag ? h.radiantFlux : h.luminousFlux);
  std::printf("  start box   x %s..%s, y %s..%s, z %s..%s\n", formatLength(lo.x).c_str(),
              formatLength(hi.x).c_str(), formatLength(lo.y).c_str(), formatLength(hi.y).c_str(),
              formatLength(lo.z).c_str(), formatLength(hi.z).c_str());
  if (!h.additionalText.empty()) std::printf("  %s\n", h.additionalText.c_str());
  std::printf("  far field   the rays binned by direction in %g-degree bins\n", binDegrees);
  printSummary(summary);
}

PhotometricSummary lightFieldPhotometry(const std::string& file, uint64_t rays,
                                        double* binDegrees) {
  // Read as `ies` and `sampler` read it by default (--storage auto), so that their table matches.
  const LightField lf =
      readLightField(file, parseStorageKind("auto"), FieldReconstruction::NonNegative);
  const SamplerOptions o;
  std::optional<EmissionSampler> s;
  if (fs::is_regular_file(defaultTablePath(file))) {
    try {
      s = EmissionSampler::load(lf, defaultTablePath(file), o);
    } catch (const Error&) {  // a damaged table: built in memory, the file left as it is
    }
  }
  if (!s) s.emplace(lf, o);
  return binnedSummary(
      [&](double step) {
        FarFieldSpec spec;
        spec.rays = rays;
        spec.resolutionDeg = step;
        return farFieldIes(*s, spec);
      },
      rays, binDegrees);
}

// The photometric summary's lines (docs/PHOTOMETRY.md).
void printSummary(const PhotometricSummary& s) {
  std::printf("  photometry  %.6g lm%s\n", s.flux,
              s.lightOutputRatio
                  ? fmt::format(", light output ratio {:.2f} %", *s.lightOutputRatio).c_str()
                  : "");
  std::printf(
      "  beam        %.1f x %.1f deg (50 %%, C0-C180 x C90-C270), field %.1f x %.1f deg "
      "(10 %%)\n",
      s.c0c180.beam, s.c90c270.beam, s.c0c180.field, s.c90c270.field);
  std::printf("  maximum     %.6g cd at C %g, gamma %g deg; downward flux fraction %.2f %%\n",
              s.maxIntensity, s.maxC, s.maxGamma, s.downwardFraction);
  std::string zones;
  for (size_t z = 0; z < s.zonalFlux.size(); ++z)
    if (s.zonalFlux[z] > 1e-9 * s.flux)
      zones += fmt::format(" {}-{}: {:.4g}", 10 * z, 10 * (z + 1), s.zonalFlux[z]);
  std::printf("  zonal flux %s\n", zones.c_str());
}

void printIesInfo(const std::string& file, bool json) {
  const IesProfile p = readIes(file);
  const char* type = p.photometricType == 1 ? "C" : "B";
  std::string symmetry = "none";
  if (p.photometricType == 1) {
    const double h1 = p.horizontal.back();
    symmetry = p.horizontal.size() == 1     ? "about the axis"
               : h1 == 90                   ? "quadrants"
               : h1 == 180                  ? "bilateral (C0-C180)"
               : p.horizontal.front() == 90 ? "bilateral (C90-C270)"
                                            : "none";
  }
  double peak = 0;
  for (double c : p.candela) peak = std::max(peak, c * p.scale());
  const nlohmann::json j = {
      {"file", file},
      {"version", p.version.empty() ? "LM-63-1986" : p.version},
      {"type", type},
      {"vertical", {p.vertical.front(), p.vertical.back(), p.vertical.size()}},
      {"horizontal", {p.horizontal.front(), p.horizontal.back(), p.horizontal.size()}},
      {"symmetry", symmetry},
      {"tilt", p.tilt.mode},
      {"zonalLumens", p.totalFlux()},
      {"peakCandela", peak},
      {"lumensPerLamp", p.lumensPerLamp},
      {"multiplier", p.multiplier},
      {"openingMetres",
       {p.length * (p.unitsType == 1 ? 0.3048 : 1.0), p.width * (p.unitsType == 1 ? 0.3048 : 1.0)}},
      {"centreMetres", {p.centre().x, p.centre().y, p.centre().z}},
      {"manufacturer", p.keyword("MANUFAC")}};
  nlohmann::json jj = j;
  std::optional<PhotometricSummary> summary;
  if (p.photometricType == 1) {
    summary = photometricSummary(p, p.lampFlux());
    jj["photometry"] = summary->toJson();
  }
  if (json) {
    std::printf("%s\n", jj.dump(2).c_str());
    return;
  }
  std::printf(
      "%s: %s, type %s, %zu vertical (%g..%g deg) x %zu horizontal (%g..%g deg) angles, symmetry "
      "%s, TILT=%s\n",
      file.c_str(), j["version"].get<std::string>().c_str(), type, p.vertical.size(),
      p.vertical.front(), p.vertical.back(), p.horizontal.size(), p.horizontal.front(),
      p.horizontal.back(), symmetry.c_str(), p.tilt.mode.c_str());
  std::printf("  zonal flux  %.6g lm, peak %.6g cd%s\n", p.totalFlux(), peak,
              p.lumensPerLamp < 0 ? " (absolute photometry)" : "");
  if (!p.keyword("MANUFAC").empty()) std::printf("  %s\n", p.keyword("MANUFAC").c_str());
  if (summary) printSummary(*summary);
}

// An EULUMDAT file: its header as the file states it, and its far field as luxfield reads it (the
// type C profile in candela: zonal flux, peak), against the stated light output ratio.
void printLdtInfo(const std::string& file, bool json) {
  const EulumdatFile f = readEulumdat(file);
  const IesProfile p = eulumdatProfile(f);
  const double flux = p.totalFlux(), lamps = f.lampFlux();
  const PhotometricSummary summary = photometricSummary(p, lamps);
  const double peak = summary.maxIntensity;
  static const char* kSymmetry[] = {"none", "about the vertical axis", "about the C0-C180 plane",
                                    "about the C90-C270 plane",
                                    "about the C0-C180 and C90-C270 planes"};
  nlohmann::json sets = nlohmann::json::array();
  for (const EulumdatLampSet& l : f.lamps)
    sets.push_back({{"count", l.count},
                    {"type", l.type},
                    {"flux", l.flux},
                    {"colour", l.colour},
                    {"colourRendering", l.colourRendering},
                    {"watts", l.watts}});
  const nlohmann::json j = {{"file", file},
                            {"format", "EULUMDAT"},
                            {"company", f.company},
                            {"luminaire", f.luminaireName},
                            {"luminaireNumber", f.luminaireNumber},
                            {"reportNumber", f.reportNumber},
                            {"date", f.dateUser},
                            {"typeIndicator", f.type},
                            {"symmetryIndicator", f.symmetry},
                            {"symmetry", kSymmetry[f.symmetry]},
                            {"cPlanes", {f.planes, f.planeStep}},
                            {"gamma", {f.gamma.front(), f.gamma.back(), f.gamma.size()}},
                            {"storedPlanes", f.storedPlanes()},
                            {"lampSets", sets},
                            {"statedLightOutputRatio", f.lightOutputRatio},
                            {"statedDownwardFluxFraction", f.downwardFraction},
                            {"conversionFactor", f.conversionFactor},
                            {"luminaireMillimetres", {f.length, f.width, f.height}},
                            {"luminousAreaMillimetres", {f.areaLength, f.areaWidth}},
                            {"zonalLumens", flux},
                            {"lightOutputRatio", lamps > 0 ? 100 * flux / lamps : 0.0},
                            {"peakCandela", peak},
                            {"photometry", summary.toJson()}};
  if (json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf(
      "%s: EULUMDAT, %s, Ityp %d, symmetry %s (Isym %d), %d C planes (%d stored) x %d gamma "
      "angles (%g..%g deg)\n",
      file.c_str(), f.luminaireName.empty() ? "unnamed" : f.luminaireName.c_str(), f.type,
      kSymmetry[f.symmetry], f.symmetry, f.planes, f.storedPlanes(), f.intensities, f.gamma.front(),
      f.gamma.back());
  std::printf(
      "  zonal flux  %.6g lm of the lamps' %.6g lm: light output ratio %.2f %% (the file "
      "states %.2f %%); peak %.6g cd\n",
      flux, lamps, lamps > 0 ? 100 * flux / lamps : 0.0, f.lightOutputRatio, peak);
  std::printf("  lamps       %zu set%s, the first: %d x %s, %.6g lm, %.4g W\n", f.lamps.size(),
              f.lamps.size() == 1 ? "" : "s", f.lamps.front().count, f.lamps.front().type.c_str(),
              f.lamps.front().flux, f.lamps.front().watts);
  printSummary(summary);
}

void addSamplingCommands(CLI::App& app) {
  {
    auto a = std::make_shared<SamplerArgs>();
    CLI::App* cmd = app.add_subcommand(
        "sampler", "Build (or check) the emission table of a light field and save it beside it");
    cmd->add_option("file", a->file, "Light field (.exr)")->required();
    addSamplerOptions(cmd, *a);
    cmd->add_flag("--rebuild", a->rebuild, "Rebuild even when a valid table exists");
    cmd->add_option("--photons", a->photons, "Photons for the power statistics (0: none)")
        ->capture_default_str()
        ->check(CLI::Range(uint64_t{0}, kMaxStreamedPhotons));
    cmd->add_option("--seed", a->seed, "Random seed of those photons")->capture_default_str();
    cmd->callback([a] { runSampler(*a); });
  }
  {
    auto a = std::make_shared<RaysArgs>();
    CLI::App* cmd =
        app.add_subcommand("rays", "Write an IES TM-25 ray file of photons from a light field");
    cmd->add_option("file", a->sampler.file, "Light field (.exr)")->required();
    cmd->add_option("--count", a->count, "Number of rays")
        ->capture_default_str()
        ->check(CLI::Range(uint64_t{1}, kMaxStoredPhotons));
    cmd->add_option("--seed", a->seed, "Random seed")->capture_default_str();
    cmd->add_option("--out", a->out, "Ray file (.tm25, .tm25ray or .ray)")->required();
    addSamplerOptions(cmd, a->sampler);
    cmd->callback([a] { runRays(*a); });
  }
  {
    auto a = std::make_shared<IesArgs>();
    CLI::App* cmd = app.add_subcommand("ies",
                                       "Write the far field of a light field (or of a TM-25 ray "
                                       "file's rays, or an IES or EULUMDAT file converted) as "
                                       "IES LM-63-2019 or EULUMDAT");
    cmd->add_option("file", a->sampler.file,
                    "Light field (.exr), a TM-25 ray file (its rays binned by direction), or an "
                    "IES or EULUMDAT file (converted)")
        ->required();
    cmd->add_option("--out", a->out, "Photometric file (.ies or .ldt)")->required();
    cmd->add_option("--format", a->format, "ies or ldt (default: by --out's extension)");
    cmd->add_option("--polar", a->polar,
                    "Also draw the polar intensity diagram (.svg or .png): C0-C180 and C90-C270 "
                    "in cd/klm, the beam angle marked");
    cmd->add_option("--resolution", a->resolution, "Angular step (must divide 90 deg)")
        ->capture_default_str();
    cmd->add_option("--luminous-flux", a->luminousFlux,
                    "Absolute scale, e.g. 250lm (default: 683 lm/W on Y)");
    cmd->add_option("--rays", a->rays, "Photons binned into directions")
        ->capture_default_str()
        ->check(CLI::Range(uint64_t{1000}, kMaxStreamedPhotons));
    cmd->add_option("--seed", a->seed, "Random seed of the quasi-Monte Carlo shift")
        ->capture_default_str();
    addSamplerOptions(cmd, a->sampler);
    cmd->callback([a] { runIes(*a); });
  }
}

}  // namespace luxfield::cli
