// luxfield basis NAME [--json] [--plot FILE]: a basis, its computed dual, and their checks.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

#include "commands.h"
#include "luxfield/util/error.h"

namespace luxfield::cli {
namespace {

struct BasisArgs {
  std::string name;
  bool json = false, list = false;
  std::string plot;
  int samples = 2001;
  DualOptions dual;
};

// `samples` points over the support widened by 1% of its width on each side, so the first and
// last are outside it (0 for a compactly supported function) and every jump is visible.
nlohmann::json sampled(const PiecewisePolynomial& f, int samples) {
  const auto [lo, hi] = f.support();
  const double margin = 0.01 * (hi - lo);
  nlohmann::json x = nlohmann::json::array(), y = nlohmann::json::array();
  for (int i = 0; i < samples; ++i) {
    const double xi = (lo - margin) + (hi - lo + 2 * margin) * i / (samples - 1);
    x.push_back(xi);
    y.push_back(f(xi));
  }
  return {{"x", x}, {"y", y}};
}

void run(const BasisArgs& a) {
  if (a.list) {
    for (const std::string& n : basisNames())
      std::printf("%-8s %s\n", n.c_str(), makeBasis(n).description().c_str());
    return;
  }
  if (a.name.empty()) fail("basis: give a basis name (known: {})", fmt::join(basisNames(), ", "));
  if (a.samples < 2001) fail("--samples: at least 2001, got {}", a.samples);
  const BasisPair pair = makeBasisPairFromOptions(a.name, a.dual);
  if (!a.plot.empty()) writeBasisPlot(pair, a.plot);
  if (a.json) {
    const nlohmann::json j = {{"basis", a.name},
                              {"primal", sampled(pair.primal.function(), a.samples)},
                              {"dual", sampled(pair.dual.phiDual, a.samples)}};
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  if (!a.plot.empty()) return;
  const DualSolution& d = pair.dual;
  const auto [p0, p1] = pair.primal.support();
  const auto [d0, d1] = d.phiDual.support();
  std::printf("basis      %s: %s\n", a.name.c_str(), pair.primal.description().c_str());
  std::printf("primal     support [%g, %g], integral %.12g\n", p0, p1, pair.primal.integral());
  std::printf(
      "dual       support [%g, %g] (%g grid steps), degree %d, C^%d, %d knots per step, "
      "criterion %s%s\n",
      d0, d1, d1 - d0, d.spec.degree, d.spec.continuity, d.spec.knotsPerUnit,
      toString(d.spec.criterion).c_str(),
      d.spec.partitionOfUnity ? "" : ", WITHOUT partition of unity");
  std::printf(
      "           %d unknowns, %d independent conditions, %d degrees of freedom chosen by "
      "the criterion\n",
      d.unknowns, d.constraintRank, d.freedom);
  std::printf("           peak %.6f, lowest %.6f, integral %.12g\n", d.phiDual.maxValue(),
              d.phiDual.minValue(), d.phiDual.integral());
  std::printf("checks     biorthogonality error %.3g, partition-of-unity error %.3g\n",
              d.biorthogonalityError, d.partitionError);
}

}  // namespace

void addBasisCommand(CLI::App& app) {
  auto args = std::make_shared<BasisArgs>();
  CLI::App* cmd = app.add_subcommand("basis", "Show a basis and its computed biorthogonal dual");
  cmd->add_option("name", args->name, "Basis name (see --list)");
  cmd->add_flag("--list", args->list, "List the registered bases");
  cmd->add_flag("--json", args->json,
                "Print {basis, primal:{x,y}, dual:{x,y}} sampled over each whole support");
  cmd->add_option("--plot", args->plot,
                  "Draw the basis and its dual (like the paper's Fig. 4): .svg or .png");
  cmd->add_option("--samples", args->samples, "Samples per function in --json (>= 2001)");
  addDualOptions(cmd, args->dual);
  cmd->callback([args] { run(*args); });
}

}  // namespace luxfield::cli
