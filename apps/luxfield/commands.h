// The CLI: main.cpp owns the global options and the error boundary; each subcommand lives in
// its own cmd_<name>.cpp and registers itself through one of these functions.
#pragma once

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

#include "luxfield/basis/dual.h"
#include "luxfield/basis/filters.h"

namespace luxfield::cli {

void addBasisCommand(CLI::App& app);
void addFiltersCommand(CLI::App& app);
void addDemoCommand(CLI::App& app);
void addLightFieldCommands(CLI::App& app);
void addAcquireCommands(CLI::App& app);
void addProcessCommand(CLI::App& app);
void addSamplingCommands(CLI::App& app);
void addRenderCommand(CLI::App& app);
// `luxfield info` of a TM-25 ray file or an IES LM-63 file.
void printRaysInfo(const std::string& file, bool json);
void printIesInfo(const std::string& file, bool json);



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

}  // namespace luxfield::cli
