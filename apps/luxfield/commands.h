// The CLI: main.cpp owns the global options and the error boundary; each subcommand lives in
// its own cmd_<name>.cpp and registers itself through one of these functions.
#pragma once

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "luxfield/acquire/accuracy.h"
#include "luxfield/acquire/rays.h"
#include "luxfield/basis/dual.h"
#include "luxfield/basis/filters.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/photometry/summary.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/util/limits.h"

namespace luxfield::cli {

// The command-line flag of a library parameter (ParameterError::parameter): "max photons" ->
// "--max-photons", and the few whose flag is spelled otherwise ("plane resolution" -> "--res").
std::string flagOf(const std::string& parameter);

void addBasisCommand(CLI::App& app);
void addFiltersCommand(CLI::App& app);
void addDemoCommand(CLI::App& app);
void addLightFieldCommands(CLI::App& app);
void addAcquireCommands(CLI::App& app);
void addProcessCommand(CLI::App& app);
void addCheckCommand(CLI::App& app);
void addCalibrateCommand(CLI::App& app);
void addSamplingCommands(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addPlanCommand(CLI::App& app);
void addStudyCommand(CLI::App& app);
// `luxfield info` of a TM-25 ray file or an IES LM-63 file.
void addImportCommand(CLI::App& app);
void printRaysInfo(const std::string& file, bool json);
// An output folder made for a long job (ensureOutputDirectory): removed again at the end of the
// scope if this run created it and it is still empty, so that an interrupted or failed run leaves
// no empty folder behind (the studies write their results as they go).
class OutputFolder {
 public:
  explicit OutputFolder(const std::filesystem::path& dir);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

 private:
  std::filesystem::path dir_;
  bool created_;
};

void printIesInfo(const std::string& file, bool json);
void printLdtInfo(const std::string& file, bool json);
// The photometric summary of a light field's far field: `rays` photons of its non-negative field
// binned as `luxfield ies` does (683 lm/W on Y), in the bins binnedSummary chooses. The emission
// table beside the file is used when it is valid, else one is built in memory: `info` writes
// nothing.
PhotometricSummary lightFieldPhotometry(const std::string& file, uint64_t rays,
                                        double* binDegrees = nullptr);
// The summary's lines as `info` prints them (docs/PHOTOMETRY.md).
void printSummary(const PhotometricSummary& s);
// What `luxfield info --json` prints for a light field (its header and a summary).
nlohmann::json infoJson(const LightField& lf, const std::string& file);

// Options that override a basis's default dual space (shared by basis and filters).
struct DualOptions {
  std::optional<double> halfWidth;
  std::optional<int> degree, continuity, knotsPerUnit;
  std::optional<std::string> criterion;
  bool noPartitionOfUnity = false;
};
void addDualOptions(CLI::App* cmd, DualOptions& o);
DualSpec resolveDualSpec(const Basis1D& basis, const DualOptions& o);
BasisPair makeBasisPairFromOptions(const std::string& name, const DualOptions& o);

struct FiltersArgs {
  std::string basis = "bellq";
  std::string dualWidth = "30mm";
  double dpi = 1016;
  std::string out;
  std::string filmRange;
  int filmLevels = 4096;
  DualOptions dual;
};
// Writes DIR/dual_positive.png, dual_negative.png, dual_ideal.exr and filters.json, all or
// nothing.
FilterSlides writeFilters(const FiltersArgs& a);

// A luminaire model and its parameters from the command line (project, simulate).
struct LuminaireOptions {
  std::string name;
  std::vector<std::string> keyValues;  // --param key=value
  std::string focalLength, aperture, slideWidth, focus, slide, focusOffset;
  std::optional<double> radiance;
  nlohmann::json params() const;
  bool anyModelOption() const;
};
void addLuminaireOptions(CLI::App* cmd, LuminaireOptions& o, const std::string& nameHelp);

// Writes the Figure-4 style plot (primal and dual) for a basis pair.
void writeBasisPlot(const BasisPair& pair, const std::string& path);

// The error budget (acquire/accuracy.h) on the command line: the planes from --evaluate (or the
// luminaire's far plane and a quarter), and the printed table.
std::vector<EvaluationPlane> budgetPlanes(const Luminaire& lum, const std::string& evaluate,
                                          int res, double zS);
void printBudget(const ErrorBudget& b);
// The convergence study (luxfield study convergence; the demo runs a small one).
struct ConvergenceOptions {
  std::vector<std::string> luminaires, setups, prefilters;
  std::vector<int> levels;
  int resolution = 100;
  double gap = 0.02, sensorDistance = 0.035, samplingAccuracy = 0.05, truthAccuracy = 0.01,
         maxCost = 2e8;
  int64_t maxPhotons =
      int64_t{1} << 25;  // forward photons per run (the sampling accuracy is reached or this)
  uint64_t seed = 1;
};
struct ConvergenceRun {
  std::string luminaire, setup, prefilter, skipped;
  int views = 0, photographs = 0;
  double pixelViews = 0, seconds = 0;
  std::vector<double> error;  // far, near
};
struct ConvergenceResult {
  std::vector<ConvergenceRun> runs;
};
// What the studies measure a luminaire against: its far and near evaluation planes, the beam's
// extent on S and its slopes' tails.
struct StudyLuminaire {
  bool isProjector = false;
  double far = 0, half = 0, pFar = 0;
  BeamExtent beam, tails;
  std::vector<EvaluationPlane> planes;  // far, near
};
StudyLuminaire studyLuminaire(const Luminaire& lum, const ConvergenceOptions& o);
// The study's measurement of a luminaire: N x N views covering the beam, M pixels aligned with the
// far plane's (setup B), the ideal filter, the exact integral for the projector and forward
// photons otherwise (backward Monte Carlo for the pinhole).
SimulationSpec studySpec(const StudyLuminaire& study, const std::string& setup,
                         const std::string& prefilter, int N, const ConvergenceOptions& o);
// `afterLuminaire` (optional) sees the runs so far after each luminaire (the CLI writes them, so a
// long study keeps what it has done).
ConvergenceResult runConvergenceStudy(
    const ConvergenceOptions& o,
    const std::function<void(const ConvergenceResult&)>& afterLuminaire = {});
// convergence.json, convergence.md (tables with the fitted rates) and the log-log plots
// convergence_<luminaire>_<setup>_<far|near>{.svg,.png,_photos.svg} in dir.
void writeConvergence(const ConvergenceOptions& o, const ConvergenceResult& r,
                      const std::filesystem::path& dir);
double convergenceRate(const std::vector<std::pair<double, double>>& xe);

// The reconstruction study (luxfield study reconstruction): a measured light field's signed,
// non-negative and clamped readings against its luminaire's truth on the given planes.
struct ReconstructionOptions {
  uint64_t photons = 4000000, seed = 1;
  double truthAccuracy = 0.01;
  std::string pictures;  // folder for the per-plane pictures; empty: none
};
struct ReconstructionRow {
  std::string plane;
  double distance = 0, truthError = 0;
  double signedError = 0, nonnegativeError = 0;      // projections against the truth
  double signedUnclampedError = 0;                   // the signed one without the irradiance clamp
  double photonsError = 0, clampedPhotonsError = 0;  // binned photons against the truth
  double photonsAgainstProjection = 0;             // non-negative photons against their projection
  double photonNoise = 0, clampedPhotonNoise = 0;  // the photons' own relative noise
};
struct ReconstructionStudy {
  std::string name;
  double negativeShare = 0, mostNegative = 0, movedFlux = 0, seconds = 0;
  int steps = 0;
  double eq10 = 0, nonnegativeFlux = 0, photonFlux = 0, clampedPhotonFlux = 0;  // luminance
  std::vector<ReconstructionRow> rows;
};
ReconstructionStudy studyReconstruction(const std::string& name, const Luminaire& lum,
                                        const LightField& measured,
                                        const std::vector<EvaluationPlane>& planes,
                                        const ReconstructionOptions& o);
nlohmann::json toJson(const ReconstructionStudy& r);
std::string reconstructionTable(const std::vector<ReconstructionStudy>& studies);  // markdown
void addReconstructionStudy(CLI::App* study);

// --reconstruction (nonnegative, clamped or signed; docs/METHOD.md section 3.1): the light field a
// command reads. A command that emits photons or rays (`emits`) refuses signed.
FieldReconstruction parseReconstructionOption(const std::string& text, bool emits);
inline constexpr const char* kReconstructionHelp =
    "Which field to read: nonnegative (the measurement made non-negative, keeping its flux: every "
    "consumer "
    "agrees), clamped (the paper: each consumer clamps after its own reconstruction) or signed "
    "(the measured "
    "coefficients as they are)";

// "a,b,c" as its items; an empty item is an error naming `what` (the option).
std::vector<std::string> splitList(const std::string& s, const std::string& what);

// "3%" or "0.03".
double parseFraction(const std::string& text, const std::string& what);
// The simulate command line of a planned measurement (every option spelled out, no --out).
std::vector<std::string> simulateCommandLine(const std::string& luminaire,
                                             const nlohmann::json& params,
                                             const SimulationSpec& spec);

}  // namespace luxfield::cli
