// luxfield filters --basis bellq --dual-width 30mm --dpi 1016 --out DIR
// Print-ready positive and negative slides of the 2D dual filter, and filters.json.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "luxfield/basis/filters.h"
#include "luxfield/util/error.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/units.h"

namespace luxfield::cli {

FilterSlides writeFilters(const FiltersArgs& a) {
  if (a.out.empty()) fail("filters: --out DIR is required");
  FilterOptions o;
  o.dualWidth = parsePositiveLength(a.dualWidth, "--dual-width");
  o.dpi = a.dpi;
  if (!a.filmRange.empty()) o.filmDensityRange = parseRatio(a.filmRange, "--film-density-range");
  o.filmLevels = a.filmLevels;
  const BasisPair pair = makeBasisPairFromOptions(a.basis, a.dual);
  FilterSlides s = makeFilterSlides(pair, o);
  writeFilterFolder(a.out, pair, s);
  return s;
}

namespace {
void run(const FiltersArgs& a) {
  // The rule of every command that writes a folder (calibrate, --write-capture): a new or empty
  // one, so that slides already printed from are never replaced unseen.
  std::error_code ec;
  namespace fs = std::filesystem;
  if (fs::exists(a.out, ec) && !(fs::is_directory(a.out, ec) && fs::is_empty(a.out, ec)))
    fail("--out: {} exists and is not an empty folder (nothing is overwritten)", a.out);
  const FilterSlides s = writeFilters(a);
  if (quiet()) return;
  std::printf("wrote %s/{dual_positive.png, dual_negative.png, dual_ideal.exr, filters.json}\n",
              a.out.c_str());
  std::printf("  %d x %d pixels at %g dpi (pitch %s), grid step %s\n", s.side, s.side, s.dpi,
              formatLength(s.pixelPitch).c_str(), formatLength(s.gridStep).c_str());
  std::printf("  combine: E = %.6f * E_positive - %.6f * E_negative\n", s.scalePositive,
              s.scaleNegative);
  std::printf(
      "  printed vs ideal: max %.3g (%.3g of peak), rms %.3g, integral error %.3g, "
      "biorthogonality error %.3g (pixelation alone %.3g)\n",
      s.errors.maxAbs, s.errors.relativeToPeak, s.errors.rms, s.errors.integralError,
      s.errors.biorthogonality, s.pixelBiorthogonality);
}
}  // namespace

void addFiltersCommand(CLI::App& app) {
  auto a = std::make_shared<FiltersArgs>();
  CLI::App* cmd =
      app.add_subcommand("filters", "Write print-ready positive/negative dual filter slides");
  cmd->add_option("--basis", a->basis, "Reconstruction basis")->capture_default_str();
  cmd->add_option("--dual-width", a->dualWidth, "Side of the printed dual filter, with unit")
      ->capture_default_str();
  cmd->add_option("--dpi", a->dpi, "Print resolution in dots per inch")->capture_default_str();
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_option("--film-density-range", a->filmRange,
                  "Quantize as a film recorder of this dynamic range would, e.g. 1:50000");
  cmd->add_option("--film-levels", a->filmLevels, "Density steps of the film recorder")
      ->capture_default_str();
  addDualOptions(cmd, a->dual);
  cmd->callback([a] { run(*a); });
}

}  // namespace luxfield::cli
