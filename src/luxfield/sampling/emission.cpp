#include "luxfield/sampling/emission.h"
#include "luxfield/sampling/emission_internal.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>

#include "luxfield/lightfield/format.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/hash.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/qmc.h"

namespace luxfield {

constexpr EnumNames<CellSampling, 2> kCellSamplingNames{
    "cell sampling", {{{CellSampling::Uniform, "uniform"}, {CellSampling::Exact, "exact"}}}};
std::string toString(CellSampling c) { return kCellSamplingNames.name(c); }
CellSampling parseCellSampling(const std::string& s) { return kCellSamplingNames.parse(s); }
constexpr EnumNames<TableLayout, 2> kTableLayoutNames{
    "table layout", {{{TableLayout::Views, "views"}, {TableLayout::Cells, "cells"}}}};
std::string toString(TableLayout l) { return kTableLayoutNames.name(l); }
TableLayout parseTableLayout(const std::string& s) { return kTableLayoutNames.parse(s); }

namespace {

// x in [a, b] with F(x) = target for the antiderivative F of phi >= 0 (Newton, kept inside a
// bisection bracket).
double solveAntiderivative(const PiecewisePolynomial& phi, double target, double a, double b,
                           double start = NAN) {
  double lo = a, hi = b, x = start >= a && start <= b ? start : 0.5 * (a + b);
  for (int it = 0; it < 100; ++it) {
    const double f = phi.antiderivative(x) - target;
    if (f > 0)
      hi = x;
    else
      lo = x;
    if (std::abs(f) <= 1e-15 || hi - lo <= 1e-15 * std::max(1.0, std::abs(x))) break;
    const double slope = phi(x);
    double next = slope > 0 ? x - f / slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    x = next;
  }
  return std::clamp(x, a, b);
}

}  // namespace

EmissionSampler::EmissionSampler(const LightField& lf, SamplerOptions options)
    : EmissionSampler(lf, options, true) {}

EmissionSampler::EmissionSampler(const LightField& lf, SamplerOptions options, bool build)
    : lf_(&lf), options_(options) {
  if (options_.cell == CellSampling::Uniform) options_.layout = TableLayout::Cells;
  const auto start = std::chrono::steady_clock::now();
  layout();
  if (build) buildTables();
  buildSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void EmissionSampler::layout() {
  const LightFieldGeometry& g = lf_->geometry();
  const Basis1D& basis = lf_->basis().primal;
  const double lo = basis.support().first, hi = basis.support().second;
  const PiecewisePolynomial& phi = basis.function();
  auto axis = [&](int views, double& first, std::vector<std::vector<Overlap>>& overlaps,
                  auto offset) {
    first = std::floor(lo);
    const int count = static_cast<int>(std::ceil(views - 1 + hi) - first);
    overlaps.assign(static_cast<size_t>(count), {});
    for (int I = 0; I < count; ++I) {
      const double a = first + I;
      for (int m = 0; m < views; ++m) {
        const double area = phi.integral(a - m, a + 1 - m);
        if (area > 0) overlaps[static_cast<size_t>(I)].push_back({m, area, offset(m)});
      }
    }
    return count;
  };
  NI_ = axis(g.Nu, firstU_, overlapU_, [&](int m) { return g.offsetS(m); });
  NJ_ = axis(g.Nv, firstV_, overlapV_, [&](int n) { return g.offsetT(n); });
  if (static_cast<int64_t>(NI_) * NJ_ > (1 << 24))
    fail("emission sampler: {} x {} S intervals is too many", NI_, NJ_);
  auto windows = [](const std::vector<std::vector<Overlap>>& overlaps, int size,
                    std::vector<int>& first, std::vector<int>& width) {
    first.assign(overlaps.size(), 0);
    width.assign(overlaps.size(), 1);
    for (size_t I = 0; I < overlaps.size(); ++I) {
      if (overlaps[I].empty()) continue;
      int a = INT32_MAX, b = INT32_MIN;
      for (const Overlap& o : overlaps[I]) {
        a = std::min(a, o.offset);
        b = std::max(b, o.offset + size);
      }
      first[I] = a;
      width[I] = b - a;
    }
  };
  windows(overlapU_, g.W, K0_, Ws_);
  windows(overlapV_, g.H, L0_, Hs_);
  offset2_.assign(static_cast<size_t>(NI_) * NJ_ + 1, 0);
  offset3_.assign(static_cast<size_t>(NI_) * NJ_ + 1, 0);
  for (int I = 0; I < NI_; ++I)
    for (int J = 0; J < NJ_; ++J) {
      const size_t b = static_cast<size_t>(I) * NJ_ + J;
      offset2_[b + 1] = offset2_[b] + static_cast<size_t>(Ws_[static_cast<size_t>(I)]);
      offset3_[b + 1] = offset3_[b] + static_cast<size_t>(Ws_[static_cast<size_t>(I)]) *
                                          Hs_[static_cast<size_t>(J)];
    }
  if (offset3_.back() > (size_t{1} << 34))
    fail("emission sampler: {} cells is too many", offset3_.back());
  // phi's inverse antiderivative at kInverseNodes levels: brackets and starts for the Newton step.
  phi_.build(phi);
  constexpr size_t n = kInverseNodes - 1;
  inverseNodes_.assign(kInverseNodes, {0.0, 0.0});
  inverseNodes_.front().x = lo;
  inverseNodes_.back().x = hi;
  for (size_t i = 1; i < n; ++i)
    inverseNodes_[i].x = phi_.solve(phi_.total * static_cast<double>(i) / static_cast<double>(n),
                                    inverseNodes_[i - 1].x, hi, NAN);
  for (InverseNode& node : inverseNodes_) {
    const double p = phi_(std::min(node.x, std::nextafter(hi, lo)));
    node.slope = p > 1e-6 * phi.maxValue() ? phi_.total / p / static_cast<double>(n)
                                           : 0;  // 0: phi vanishes there
  }
  // The intervals where the Newton step alone suffices: inside one piece, phi above 0 at both
  // ends, and the step's result equal to the bracketed solve's at eight points of the interval
  // (its start and every eighth of it on).
  inversePiece_.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const double a = inverseNodes_[i].x, b = inverseNodes_[i + 1].x;
    const int p = phi_.piece(a);
    if (p < 0 || !(inverseNodes_[i].slope > 0 && inverseNodes_[i + 1].slope > 0) ||
        !(b < phi_.breaks[static_cast<size_t>(p) + 1]))
      continue;
    bool same = true;
    for (int q = 0; q < 8 && same; ++q) {
      const double r = (static_cast<double>(i) + q / 8.0) / static_cast<double>(n);
      const InverseStart st = inverseStart(r);
      const double target = r * phi_.total;
      same = std::abs(phi_.newtonOnPiece(p, target, st.a, st.b, st.x) -
                      phi_.solve(target, st.a, st.b, st.x)) <= 1e-14 * (hi - lo);
    }
    if (same) inversePiece_[i] = p;
  }
  if (views()) {
    rowBlocks_ = (g.W + kViewBlock - 1) / kViewBlock;
    for (int level = 0; level < 4; ++level)
      levels_[static_cast<size_t>(level)].cdf.allocate(
          levelHasCumulative(level) ? levelEntries(level) : 0);
    return;
  }
  levels_[0].cdf.assign(static_cast<size_t>(NI_), 0);
  levels_[1].cdf.assign(static_cast<size_t>(NI_) * NJ_, 0);
  levels_[2].cdf.allocate(offset2_.back());  // filled block by block, in parallel
  levels_[3].cdf.allocate(offset3_.back());
}

size_t EmissionSampler::levelEntries(int level) const {
  const LightFieldGeometry& g = lf_->geometry();
  if (views()) {
    if (level == 0) return g.viewCount();
    if (level == 1)
      return g.viewCount() * static_cast<size_t>(g.H) * static_cast<size_t>(rowBlocks_);
    return 0;
  }
  if (level == 0) return static_cast<size_t>(NI_);
  if (level == 1) return static_cast<size_t>(NI_) * NJ_;
  return level == 2 ? offset2_.back() : offset3_.back();
}

bool EmissionSampler::levelHasLookup(int level) const {
  return options_.lookup != Lookup::Binary && !(views() && level >= 2);
}

// The views layout's alias lookups need no cumulative table (its pdf comes from the coefficients).
bool EmissionSampler::levelHasCumulative(int level) const {
  return !views() || (level < 2 && options_.lookup != Lookup::Alias);
}

size_t EmissionSampler::lookupEntries(int level) const {
  return levelHasLookup(level) ? levelEntries(level) : 0;
}

uint64_t EmissionSampler::dataKey(const LightField& lf) {
  uint64_t h = mixBits(0x6c7866u ^ detail::kTableVersion);
  const std::string header = lightFieldHeader(lf).dump();
  for (char c : header) h = mixBits(h ^ static_cast<unsigned char>(c));
  // The decoded data view by view, hashed in parallel (without a copy of the whole), then
  // combined in order.
  const LightFieldGeometry& g = lf.geometry();
  std::vector<uint64_t> parts(g.viewCount());
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
    const int m = static_cast<int>(v % g.Nu), n = static_cast<int>(v / g.Nu);
    uint64_t a = mixBits(static_cast<uint64_t>(v)), b = ~a, c = a ^ 0x5bd1e995u;
    for (int j = 0; j < g.H; ++j)
      for (int k = 0; k < g.W; ++k) {  // three independent lanes
        const Color e = lf.E(m, n, k, j);
        a = mixBits(a ^ std::bit_cast<uint32_t>(static_cast<float>(e.r)));
        b = mixBits(b ^ std::bit_cast<uint32_t>(static_cast<float>(e.g)));
        c = mixBits(c ^ std::bit_cast<uint32_t>(static_cast<float>(e.b)));
      }
    parts[static_cast<size_t>(v)] = mixBits(a ^ (b << 1) ^ (c << 2));
  });
  for (uint64_t p : parts) h = mixBits(h ^ p);
  return mixBits(h ^ (g.viewCount() * g.pixelsPerView() * 3) ^
                 static_cast<uint64_t>(lf.storageKind()));
}

double EmissionSampler::proposalCoefficient(int m, int n, int K, int L) const {
  const LightFieldGeometry& g = lf_->geometry();
  const int k = K - g.offsetS(m), j = L - g.offsetT(n);
  if (k < 0 || k >= g.W || j < 0 || j >= g.H) return 0;
  return proposal_[((static_cast<size_t>(n) * g.Nu + m) * g.H + j) * g.W + k];
}

void EmissionSampler::buildLookup(int level, size_t offset, size_t n) {
  Level& l = levels_[static_cast<size_t>(level)];
  std::span<const double> cdf(&l.cdf[offset], n);
  if (options_.lookup == Lookup::Inverted)
    buildGuide(cdf, std::span<uint32_t>(&l.guide[offset], n));
  else if (options_.lookup == Lookup::Alias)
    buildAlias(cdf, std::span<AliasEntry>(&l.alias[offset], n));
}

void EmissionSampler::buildTables() {
  const LightFieldGeometry& g = lf_->geometry();
  for (size_t i = 0; i < levels_.size(); ++i) {
    Level& l = levels_[i];
    l.alias.allocate(options_.lookup == Lookup::Alias ? lookupEntries(static_cast<int>(i)) : 0);
    l.guide.allocate(options_.lookup == Lookup::Inverted ? lookupEntries(static_cast<int>(i)) : 0);
  }
  if (views()) {
    buildViewTables();
    computeFluxScale();
    return;
  }
  // 1. The proposal coefficients E+ (mean of the clamped channels).
  proposal_.allocate(g.viewCount() * g.pixelsPerView());
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
    const int m = static_cast<int>(v % g.Nu), n = static_cast<int>(v / g.Nu);
    for (int j = 0; j < g.H; ++j)
      for (int k = 0; k < g.W; ++k) {
        const Color e = lf_->E(m, n, k, j);
        proposal_[((static_cast<size_t>(v)) * g.H + j) * g.W + k] = static_cast<float>(
            (std::max(0.0, double{e.r}) + std::max(0.0, double{e.g}) + std::max(0.0, double{e.b})) /
            3);
      }
  });
  // 2. Per block: the cell weights, each column's conditional P(L | I, J, K) and its lookup, the
  //    block's P(K | I, J) and its lookup.
  std::vector<double> blockTotal(static_cast<size_t>(NI_) * NJ_, 0.0);
  parallelFor(0, static_cast<int64_t>(NI_) * NJ_, [&](int64_t bi) {
    const size_t b = static_cast<size_t>(bi);
    const int I = static_cast<int>(bi / NJ_), J = static_cast<int>(bi % NJ_);
    const int Ws = Ws_[static_cast<size_t>(I)], Hs = Hs_[static_cast<size_t>(J)];
    const int K0 = K0_[static_cast<size_t>(I)], L0 = L0_[static_cast<size_t>(J)];
    double* cells = &levels_[3].cdf[offset3_[b]];  // column-major: column K, then row L
    std::fill_n(cells, static_cast<size_t>(Ws) * Hs, 0.0);
    for (const Overlap& ou : overlapU_[static_cast<size_t>(I)])
      for (const Overlap& ov : overlapV_[static_cast<size_t>(J)]) {
        const double a = ou.area * ov.area;
        const int dk = g.offsetS(ou.view) - K0, dj = g.offsetT(ov.view) - L0;
        const float* view =
            &proposal_[(static_cast<size_t>(ov.view) * g.Nu + ou.view) * g.pixelsPerView()];
        for (int j = 0; j < g.H; ++j) {
          const float* row = view + static_cast<size_t>(j) * g.W;
          double* out = cells + static_cast<size_t>(dk) * Hs + (j + dj);
          for (int k = 0; k < g.W; ++k) out[static_cast<size_t>(k) * Hs] += a * row[k];
        }
      }
    thread_local std::vector<double> weights, columns;
    weights.resize(static_cast<size_t>(Hs));
    columns.resize(static_cast<size_t>(Ws));
    for (int K = 0; K < Ws; ++K) {
      std::span<double> column(cells + static_cast<size_t>(K) * Hs, static_cast<size_t>(Hs));
      std::copy(column.begin(), column.end(), weights.begin());
      columns[static_cast<size_t>(K)] = buildCumulative(weights, column);
      buildLookup(3, offset3_[b] + static_cast<size_t>(K) * Hs, static_cast<size_t>(Hs));
    }
    blockTotal[b] = buildCumulative(
        columns, std::span<double>(&levels_[2].cdf[offset2_[b]], static_cast<size_t>(Ws)));
    buildLookup(2, offset2_[b], static_cast<size_t>(Ws));
  });
  // 3. P(J | I) and P(I).
  std::vector<double> rows(static_cast<size_t>(NI_));
  for (int I = 0; I < NI_; ++I) {
    rows[static_cast<size_t>(I)] = buildCumulative(
        std::span<const double>(&blockTotal[static_cast<size_t>(I) * NJ_],
                                static_cast<size_t>(NJ_)),
        std::span<double>(&levels_[1].cdf[static_cast<size_t>(I) * NJ_], static_cast<size_t>(NJ_)));
    buildLookup(1, static_cast<size_t>(I) * NJ_, static_cast<size_t>(NJ_));
  }
  totalWeight_ = buildCumulative(rows, levels_[0].cdf);
  buildLookup(0, 0, static_cast<size_t>(NI_));
  computeViewMass();
  // Eq. 10 for the proposal: sum of A A E+ ds dt over all cells (grid-unit A, so du dv cancel).
  proposalFlux_ = totalWeight_ * g.ds * g.dt;
  computeFluxScale();
}

void EmissionSampler::computeFluxScale() {
  fluxScale_ = {1, 1, 1};
  const Color eq10 = lf_->totalFlux();
  clampedFlux_ = eq10;
  // Without negative coefficients the proposal (the mean over R, G, B of max(E, 0)) is the mean of
  // E, so its flux is the mean Eq. 10 flux; only a larger one says some coefficient is negative.
  if (!(totalWeight_ > 0) || proposalFlux_ <= (eq10[0] + eq10[1] + eq10[2]) / 3 * (1 + 1e-6))
    return;
  // The mean photon power over a fixed quasi-random point set: the clamped light field's flux.
  constexpr int64_t kPoints = int64_t{1} << 18, kBlock = 4096;
  std::vector<Color> partial(static_cast<size_t>(kPoints / kBlock));
  const R4Sequence seq(0xf1c5);
  parallelFor(0, kPoints / kBlock, [&](int64_t b) {
    Color sum{0, 0, 0};
    for (int64_t i = b * kBlock; i < (b + 1) * kBlock; ++i) {
      const EmissionSample e = sample({seq(i, 0), seq(i, 1), seq(i, 2), seq(i, 3)});
      for (size_t c = 0; c < 3; ++c) sum[c] += e.power[c];
    }
    partial[static_cast<size_t>(b)] = sum;
  });
  Color total{0, 0, 0};
  for (const auto& p : partial)
    for (size_t c = 0; c < 3; ++c) total[c] += p[c];
  for (size_t c = 0; c < 3; ++c) {
    clampedFlux_[c] = total[c] / static_cast<double>(kPoints);
    fluxScale_[c] = clampedFlux_[c] > 0 && eq10[c] > 0 ? eq10[c] / clampedFlux_[c] : 1.0;
  }
}

void EmissionSampler::computeViewMass() {
  const LightFieldGeometry& g = lf_->geometry();
  if (views()) return computeViewMassViews();
  viewMass_.assign(g.viewCount(), 0.0);
  for (size_t v = 0; v < g.viewCount(); ++v) {
    double m = 0;
    const float* p = &proposal_[v * g.pixelsPerView()];
    for (size_t i = 0; i < g.pixelsPerView(); ++i) m += p[i];
    viewMass_[v] = m;
  }
}

template <typename Weight>
std::optional<EmissionSampler::MixturePick> EmissionSampler::pickViews(int I, int J,
                                                                       Weight&& weight, double u,
                                                                       double ru, double rv) const {
  const std::vector<Overlap>& ou = overlapU_[static_cast<size_t>(I)];
  const std::vector<Overlap>& ov = overlapV_[static_cast<size_t>(J)];
  double total = 0;
  for (const Overlap& a : ou)
    for (const Overlap& b : ov) total += a.area * b.area * weight(a.view, b.view);
  const double target = u * total;
  const Overlap *cu = nullptr, *cv = nullptr;
  double chosen = 0, before = 0, acc = 0;
  for (const Overlap& a : ou) {
    for (const Overlap& b : ov) {
      const double w = a.area * b.area * weight(a.view, b.view);
      if (w <= 0) continue;
      cu = &a;
      cv = &b;
      chosen = w;
      before = acc;
      acc += w;
      if (acc > target) break;
    }
    if (acc > target) break;
  }
  if (!cu) return std::nullopt;
  const PiecewisePolynomial& phi = lf_->basis().primal.function();
  const double x0 = firstU_ + I - cu->view, y0 = firstV_ + J - cv->view;
  return MixturePick{
      cu->view + solveAntiderivative(phi, phi.antiderivative(x0) + ru * cu->area, x0, x0 + 1),
      cv->view + solveAntiderivative(phi, phi.antiderivative(y0) + rv * cv->area, y0, y0 + 1),
      clampRemainder((target - before) / chosen)};
}

EmissionSampler::PositionSample EmissionSampler::samplePosition(const Uniform3& u) const {
  const LightFieldGeometry& g = lf_->geometry();
  PositionSample out;
  if (!(totalWeight_ > 0)) return out;
  if (views()) {  // a view by its mass (level 0), then phi_m and phi_n
    const DiscreteSample sv = pick(0, 0, g.viewCount(), u[0]);
    const int m = static_cast<int>(sv.index % static_cast<uint32_t>(g.Nu)),
              n = static_cast<int>(sv.index / static_cast<uint32_t>(g.Nu));
    out.u = g.uView(0) + (m + inversePhi(sv.remainder)) * g.du;
    out.v = g.vView(0) + (n + inversePhi(u[1])) * g.dv;
    out.pdfArea = positionPdf(out.u, out.v);
    return out;
  }
  const DiscreteSample sI = pick(0, 0, static_cast<size_t>(NI_), u[0]);
  const int I = static_cast<int>(sI.index);
  const DiscreteSample sJ = pick(1, static_cast<size_t>(I) * NJ_, static_cast<size_t>(NJ_), u[1]);
  const int J = static_cast<int>(sJ.index);
  const auto pick = pickViews(
      I, J, [&](int m, int n) { return viewMass_[static_cast<size_t>(n) * g.Nu + m]; }, u[2],
      sI.remainder, sJ.remainder);
  if (!pick) return out;
  const double gu = pick->gu, gv = pick->gv;
  out.u = g.uView(0) + gu * g.du;
  out.v = g.vView(0) + gv * g.dv;
  out.pdfArea = positionPdf(out.u, out.v);
  return out;
}

double EmissionSampler::positionPdf(double u, double v) const {
  const LightFieldGeometry& g = lf_->geometry();
  if (!(totalWeight_ > 0)) return 0;
  const double gu = (u - g.uView(0)) / g.du, gv = (v - g.vView(0)) / g.dv;
  const double fi = std::floor(gu - firstU_), fj = std::floor(gv - firstV_);
  if (!(fi >= 0 && fi < NI_ && fj >= 0 && fj < NJ_)) return 0;
  const PiecewisePolynomial& phi = lf_->basis().primal.function();
  double sum = 0;
  for (const Overlap& a : overlapU_[static_cast<size_t>(fi)]) {
    const double wu = phi(gu - a.view);
    if (wu == 0) continue;
    for (const Overlap& b : overlapV_[static_cast<size_t>(fj)])
      sum += wu * phi(gv - b.view) * viewMass_[static_cast<size_t>(b.view) * g.Nu + a.view];
  }
  return sum / (totalWeight_ * g.du * g.dv);
}

const Buffer<float>& EmissionSampler::sweep() const {
  std::call_once(*sweepOnce_, [this] { computeSweep(); });
  return sweep_;
}

void EmissionSampler::computeSweep() const {
  {
    const LightFieldGeometry& g = lf_->geometry();
    const int hw = std::max(1, std::abs(g.sw)), hh = std::max(1, std::abs(g.sh));
    sweep_.allocate(g.viewCount() * g.pixelsPerView());
    parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
      std::vector<float> own;
      const float* src = nullptr;
      if (views()) {  // E+ from the coefficients
        own.resize(g.pixelsPerView());
        const int m = static_cast<int>(v % g.Nu), n = static_cast<int>(v / g.Nu);
        for (int j = 0; j < g.H; ++j)
          for (int k = 0; k < g.W; ++k)
            own[static_cast<size_t>(j) * g.W + k] =
                static_cast<float>(positiveSum(lf_->E(m, n, k, j)));
        src = own.data();
      } else {
        src = &proposal_[static_cast<size_t>(v) * g.pixelsPerView()];
      }
      float* dst = &sweep_[static_cast<size_t>(v) * g.pixelsPerView()];
      std::vector<double> row(static_cast<size_t>(g.W) * g.H);
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) {
          double sum = 0;
          for (int dk = std::max(0, k - hw); dk <= std::min(g.W - 1, k + hw); ++dk)
            sum += src[static_cast<size_t>(j) * g.W + dk];
          row[static_cast<size_t>(j) * g.W + k] = sum / (2 * hw + 1);
        }
      for (int j = 0; j < g.H; ++j)
        for (int k = 0; k < g.W; ++k) {
          double sum = 0;
          for (int dj = std::max(0, j - hh); dj <= std::min(g.H - 1, j + hh); ++dj)
            sum += row[static_cast<size_t>(dj) * g.W + k];
          dst[static_cast<size_t>(j) * g.W + k] = static_cast<float>(sum / (2 * hh + 1));
        }
    });
  }
}

double EmissionSampler::towardsWeights(Vec3 x, std::vector<double>& w) const {
  const LightFieldGeometry& g = lf_->geometry();
  w.assign(g.viewCount(), 0.0);
  const double h = x.z - g.zS;
  if (!(h > 0)) return 0;
  const double f = g.d / h;
  const Buffer<float>& sw = sweep();
  double total = 0;
  for (int n = 0; n < g.Nv; ++n) {
    const double vn = g.vView(n), t = vn + (x.y - vn) * f;
    const int j = static_cast<int>(std::floor((t - g.t0()) / g.dt)) - g.offsetT(n);
    if (j < 0 || j >= g.H) continue;
    for (int m = 0; m < g.Nu; ++m) {
      const double um = g.uView(m), sx = um + (x.x - um) * f;
      const int k = static_cast<int>(std::floor((sx - g.s0()) / g.ds)) - g.offsetS(m);
      if (k < 0 || k >= g.W) continue;
      const double e = sw[((static_cast<size_t>(n) * g.Nu + m) * g.H + j) * g.W + k];
      w[static_cast<size_t>(n) * g.Nu + m] = e;
      total += e;
    }
  }
  return total;
}

EmissionSampler::PositionSample EmissionSampler::samplePositionTowards(Vec3 x,
                                                                       const Uniform3& u) const {
  const LightFieldGeometry& g = lf_->geometry();
  if (u[2] < 0.5) {
    PositionSample p = samplePosition({u[0], u[1], 2 * u[2]});
    if (p.pdfArea > 0) p.pdfArea = positionPdfTowards(x, p.u, p.v);
    return p;
  }
  thread_local std::vector<double> w;
  const double total = towardsWeights(x, w);
  if (!(total > 0)) return {};
  // A view by its weight (u[2] remapped), then u and v from its basis functions.
  const double target = (2 * u[2] - 1) * total;
  double acc = 0;
  size_t view = 0;
  for (; view + 1 < w.size(); ++view) {
    acc += w[view];
    if (acc > target && w[view] > 0) break;
  }
  if (!(w[view] > 0)) return {};
  const int m = static_cast<int>(view % static_cast<size_t>(g.Nu)),
            n = static_cast<int>(view / static_cast<size_t>(g.Nu));
  const PiecewisePolynomial& phi = lf_->basis().primal.function();
  const auto [lo, hi] = phi.support();
  const double total1 = phi.integral();
  const double gu = m + solveAntiderivative(phi, u[0] * total1, lo, hi),
               gv = n + solveAntiderivative(phi, u[1] * total1, lo, hi);
  PositionSample p;
  p.u = g.uView(0) + gu * g.du;
  p.v = g.vView(0) + gv * g.dv;
  p.pdfArea = positionPdfTowards(x, p.u, p.v);
  return p;
}

double EmissionSampler::positionPdfTowards(Vec3 x, double u, double v) const {
  const LightFieldGeometry& g = lf_->geometry();
  thread_local std::vector<double> w;
  const double total = towardsWeights(x, w);
  double towards = 0;
  if (total > 0) {
    const PiecewisePolynomial& phi = lf_->basis().primal.function();
    const auto [lo, hi] = phi.support();
    const double gu = (u - g.uView(0)) / g.du, gv = (v - g.vView(0)) / g.dv;
    const int m0 = std::max(0, static_cast<int>(std::ceil(gu - hi))),
              m1 = std::min(g.Nu - 1, static_cast<int>(std::floor(gu - lo)));
    const int n0 = std::max(0, static_cast<int>(std::ceil(gv - hi))),
              n1 = std::min(g.Nv - 1, static_cast<int>(std::floor(gv - lo)));
    double sum = 0;
    for (int n = n0; n <= n1; ++n) {
      const double pv = phi(gv - n);
      if (pv == 0) continue;
      for (int m = m0; m <= m1; ++m) sum += w[static_cast<size_t>(n) * g.Nu + m] * phi(gu - m) * pv;
    }
    towards = sum / (total * phi.integral() * phi.integral() * g.du * g.dv);
  }
  return 0.5 * towards + 0.5 * positionPdf(u, v);
}

DiscreteSample EmissionSampler::pick(int level, size_t offset, size_t n, double u) const {
  const Level& l = levels_[static_cast<size_t>(level)];
  switch (options_.lookup) {
    case Lookup::Binary:
      return sampleBinary(std::span<const double>(&l.cdf[offset], n), u);
    case Lookup::Inverted:
      return sampleGuided(std::span<const double>(&l.cdf[offset], n),
                          std::span<const uint32_t>(&l.guide[offset], n), u);
    case Lookup::Alias:
      return sampleAlias(std::span<const AliasEntry>(&l.alias[offset], n), u);
  }
  return {};
}

double EmissionSampler::pmf(int level, size_t offset, uint32_t i) const {
  const Buffer<double>& cdf = levels_[static_cast<size_t>(level)].cdf;
  return i == 0 ? cdf[offset] : cdf[offset + i] - cdf[offset + i - 1];
}

double EmissionSampler::intervalStartU(int I) const { return firstU_ + I; }
double EmissionSampler::intervalStartV(int J) const { return firstV_ + J; }

double EmissionSampler::cellProbability(int I, int J, int K, int L) const {
  if (I < 0 || I >= NI_ || J < 0 || J >= NJ_) return 0;
  const int k = K - K0_[static_cast<size_t>(I)], l = L - L0_[static_cast<size_t>(J)];
  const int Ws = Ws_[static_cast<size_t>(I)], Hs = Hs_[static_cast<size_t>(J)];
  if (k < 0 || k >= Ws || l < 0 || l >= Hs) return 0;
  if (views()) {  // w(I, J, K, L) / total, from the coefficients
    if (!(totalWeight_ > 0)) return 0;
    const LightFieldGeometry& g = lf_->geometry();
    double w = 0;
    for (const Overlap& ou : overlapU_[static_cast<size_t>(I)])
      for (const Overlap& ov : overlapV_[static_cast<size_t>(J)]) {
        const int kk = K - ou.offset, jj = L - ov.offset;
        if (kk >= 0 && kk < g.W && jj >= 0 && jj < g.H)
          w += ou.area * ov.area * positiveSum(lf_->E(ou.view, ov.view, kk, jj));
      }
    return w / totalWeight_;
  }
  const size_t b = static_cast<size_t>(I) * NJ_ + J;
  return pmf(0, 0, static_cast<uint32_t>(I)) *
         pmf(1, static_cast<size_t>(I) * NJ_, static_cast<uint32_t>(J)) *
         pmf(2, offset2_[b], static_cast<uint32_t>(k)) *
         pmf(3, offset3_[b] + static_cast<size_t>(k) * Hs, static_cast<uint32_t>(l));
}

void EmissionSampler::evaluate(int I, int J, int K, int L, double gu, double gv, Color& rgb,
                               double* proposal) const {
  const LightFieldGeometry& g = lf_->geometry();
  const std::vector<Overlap>& overlapsU = overlapU_[static_cast<size_t>(I)];
  // Sums in locals (through rgb and *proposal every term was a store and a load).
  double r = 0, gr = 0, b = 0, q = 0;
  const bool wantProposal = proposal != nullptr, fromCoefficients = views();
  auto add = [&](int m, int n, int k, int j, double w) {
    const Color e = lf_->E(m, n, k, j);
    r += w * e.r;
    gr += w * e.g;
    b += w * e.b;
    if (wantProposal)
      q += w * (fromCoefficients
                    ? positiveSum(e)
                    : proposal_[((static_cast<size_t>(n) * g.Nu + m) * g.H + j) * g.W + k]);
  };
  // The views along u whose window holds column K and whose phi is not 0 at gu, with their
  // weight and column, found once for every view along v.
  constexpr size_t kMost = 16;
  double wu[kMost];
  int mu[kMost], ku[kMost];
  size_t nu = 0;
  const bool cached = overlapsU.size() <= kMost;
  if (cached)
    for (const Overlap& ou : overlapsU) {
      const int k = K - ou.offset;
      if (k < 0 || k >= g.W) continue;
      const double w = phi_(gu - ou.view);
      if (w == 0) continue;
      wu[nu] = w;
      mu[nu] = ou.view;
      ku[nu++] = k;
    }
  for (const Overlap& ov : overlapV_[static_cast<size_t>(J)]) {
    const int j = L - ov.offset;
    if (j < 0 || j >= g.H) continue;
    const double wv = phi_(gv - ov.view);
    if (wv == 0) continue;
    if (cached) {
      for (size_t a = 0; a < nu; ++a) add(mu[a], ov.view, ku[a], j, wu[a] * wv);
      continue;
    }
    for (const Overlap& ou : overlapsU) {
      const int k = K - ou.offset;
      if (k < 0 || k >= g.W) continue;
      const double w = phi_(gu - ou.view) * wv;
      if (w != 0) add(ou.view, ov.view, k, j, w);
    }
  }
  rgb = {r, gr, b};
  if (proposal) *proposal = q;
}

void EmissionSampler::sample(std::span<const Uniform4> u, std::span<EmissionSample> out) const {
  LUXFIELD_CHECK(u.size() == out.size());
  if (views()) return sampleViews(u, out);
  for (size_t i = 0; i < u.size(); ++i) out[i] = sample(u[i]);
}

EmissionSample EmissionSampler::sample(const Uniform4& u) const {
  const LightFieldGeometry& g = lf_->geometry();
  EmissionSample out;
  if (views()) {
    sampleViews(std::span<const Uniform4>(&u, 1), std::span<EmissionSample>(&out, 1));
    return out;
  }
  if (!(totalWeight_ > 0)) return out;
  const DiscreteSample sI = pick(0, 0, static_cast<size_t>(NI_), u[0]);
  const int I = static_cast<int>(sI.index);
  const DiscreteSample sJ = pick(1, static_cast<size_t>(I) * NJ_, static_cast<size_t>(NJ_), u[1]);
  const int J = static_cast<int>(sJ.index);
  const size_t b = static_cast<size_t>(I) * NJ_ + J;
  const int Ws = Ws_[static_cast<size_t>(I)], Hs = Hs_[static_cast<size_t>(J)];
  const DiscreteSample sK = pick(2, offset2_[b], static_cast<size_t>(Ws), u[2]);
  const DiscreteSample sL =
      pick(3, offset3_[b] + static_cast<size_t>(sK.index) * Hs, static_cast<size_t>(Hs), u[3]);
  const int K = K0_[static_cast<size_t>(I)] + static_cast<int>(sK.index);
  const int L = L0_[static_cast<size_t>(J)] + static_cast<int>(sL.index);
  const double aI = firstU_ + I, aJ = firstV_ + J;
  double gu = aI + sI.remainder, gv = aJ + sJ.remainder, rt = sL.remainder;
  const double cellVolume = g.du * g.dv * g.ds * g.dt;
  if (options_.cell == CellSampling::Exact) {
    // A view by its weight in the cell, then u and v from its basis function on the intervals.
    const auto pick = pickViews(
        I, J, [&](int m, int n) { return proposalCoefficient(m, n, K, L); }, rt, sI.remainder,
        sJ.remainder);
    if (pick) {
      gu = pick->gu;
      gv = pick->gv;
      rt = pick->remainder;
    }
    finish(I, J, gu, gv, K, L, sK.remainder, rt, out);
    return out;
  }
  out.ray.u = g.uView(0) + gu * g.du;
  out.ray.v = g.vView(0) + gv * g.dv;
  out.ray.s = g.s0() + (K + sK.remainder) * g.ds;
  out.ray.t = g.t0() + (L + rt) * g.dt;
  Color rgb;
  evaluate(I, J, K, L, gu, gv, rgb, nullptr);
  // The four conditionals just looked up.
  out.pdf4 = pmf(0, 0, sI.index) * pmf(1, static_cast<size_t>(I) * NJ_, sJ.index) *
             pmf(2, offset2_[b], sK.index) *
             pmf(3, offset3_[b] + static_cast<size_t>(sK.index) * Hs, sL.index) / cellVolume;
  completeSample(rgb, out);
  return out;
}

void EmissionSampler::finish(int I, int J, double gu, double gv, int K, int L, double rs, double rt,
                             EmissionSample& out) const {
  const LightFieldGeometry& g = lf_->geometry();
  out.ray.u = g.uView(0) + gu * g.du;
  out.ray.v = g.vView(0) + gv * g.dv;
  out.ray.s = g.s0() + (K + rs) * g.ds;
  out.ray.t = g.t0() + (L + rt) * g.dt;
  Color rgb;
  double proposal = 0;
  evaluate(I, J, K, L, gu, gv, rgb, &proposal);
  out.pdf4 = proposal / (totalWeight_ * g.du * g.dv * g.ds * g.dt);
  completeSample(rgb, out);
}

bool EmissionSampler::locate(const TwoPlaneRay& r, int& I, int& J, int& K, int& L, double& gu,
                             double& gv) const {
  const LightFieldGeometry& g = lf_->geometry();
  gu = (r.u - g.uView(0)) / g.du;
  gv = (r.v - g.vView(0)) / g.dv;
  const double fi = std::floor(gu - firstU_), fj = std::floor(gv - firstV_);
  const double fk = std::floor((r.s - g.s0()) / g.ds), fl = std::floor((r.t - g.t0()) / g.dt);
  if (!(fi >= 0 && fi < NI_ && fj >= 0 && fj < NJ_)) return false;
  if (!(fk >= 0 && fk < g.globalWidth() && fl >= 0 && fl < g.globalHeight())) return false;
  I = static_cast<int>(fi);
  J = static_cast<int>(fj);
  K = static_cast<int>(fk);
  L = static_cast<int>(fl);
  return true;
}

double EmissionSampler::pdf4(const TwoPlaneRay& r) const {
  int I, J, K, L;
  double gu, gv;
  if (!(totalWeight_ > 0) || !locate(r, I, J, K, L, gu, gv)) return 0;
  const LightFieldGeometry& g = lf_->geometry();
  const double cellVolume = g.du * g.dv * g.ds * g.dt;
  if (options_.cell == CellSampling::Uniform) return cellProbability(I, J, K, L) / cellVolume;
  Color rgb;
  double proposal = 0;
  evaluate(I, J, K, L, gu, gv, rgb, &proposal);
  return proposal / (totalWeight_ * cellVolume);
}

double EmissionSampler::pdf(Vec3 origin, Vec3 direction) const {
  const LightFieldGeometry& g = lf_->geometry();
  if (!(direction.z > 0)) return 0;
  const TwoPlaneRay r = toTwoPlane(g, origin, direction);
  const Vec3 d(r.s - r.u, r.t - r.v, g.d);
  const double R = length(d);
  return pdf4(r) * R * R * R / g.d;
}

std::optional<Uniform4> EmissionSampler::invert(const TwoPlaneRay& r) const {
  if (options_.cell != CellSampling::Uniform || options_.lookup == Lookup::Alias)
    fail(
        "emission sampler: only uniform cell sampling with binary or inverted lookups has an "
        "inverse");
  int I, J, K, L;
  double gu, gv;
  if (!locate(r, I, J, K, L, gu, gv) || cellProbability(I, J, K, L) <= 0) return std::nullopt;
  const LightFieldGeometry& g = lf_->geometry();
  const size_t b = static_cast<size_t>(I) * NJ_ + J;
  const int k = K - K0_[static_cast<size_t>(I)], l = L - L0_[static_cast<size_t>(J)];
  const size_t Hs = static_cast<size_t>(Hs_[static_cast<size_t>(J)]);
  auto inv = [&](int level, size_t off, size_t n, int index, double rem) {
    return invertCumulative(
        std::span<const double>(&levels_[static_cast<size_t>(level)].cdf[off], n),
        static_cast<uint32_t>(index), rem);
  };
  const double ru = gu - (firstU_ + I), rv = gv - (firstV_ + J);
  const double rs = (r.s - g.s0()) / g.ds - K, rt = (r.t - g.t0()) / g.dt - L;
  return std::array<double, 4>{
      inv(0, 0, static_cast<size_t>(NI_), I, ru),
      inv(1, static_cast<size_t>(I) * NJ_, static_cast<size_t>(NJ_), J, rv),
      inv(2, offset2_[b], static_cast<size_t>(Ws_[static_cast<size_t>(I)]), k, rs),
      inv(3, offset3_[b] + static_cast<size_t>(k) * Hs, Hs, l, rt)};
}

size_t EmissionSampler::memoryBytes() const {
  size_t bytes = (proposal_.size() + sweep_.size()) * sizeof(float) +
                 (offset2_.size() + offset3_.size()) * sizeof(size_t) +
                 viewMass_.size() * sizeof(double) + inverseNodes_.size() * sizeof(InverseNode);
  for (const Level& l : levels_)
    bytes += l.cdf.size() * sizeof(double) + l.alias.size() * sizeof(AliasEntry) +
             l.guide.size() * sizeof(uint32_t);
  return bytes;
}

}  // namespace luxfield
