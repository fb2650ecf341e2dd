#include <vector>

#include "commands.h"
#include "luxfield/image/plot.h"

namespace luxfield::cli {

void addDualOptions(CLI::App* cmd, DualOptions& o) {
  cmd->add_option("--dual-support", o.halfWidth,
                  "Half-width of the dual's support in grid steps (bellq: 2)");
  cmd->add_option("--dual-degree", o.degree, "Polynomial degree of the dual's pieces");
  cmd->add_option("--dual-continuity", o.continuity, "Continuity C^k of the dual (-1: jumps allowed)");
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

}  // namespace luxfield::cli
