// Emission sampling of a measured light field (docs/METHOD.md section 5), generalised to
// any basis, view grid and window shift.
//
// Cells. In grid units (view m at gu = m) the S axis is cut into unit intervals
// [a_I, a_I + 1], a_I = floor(lo) + I, between neighbouring filter centres, covering the union of
// the basis supports [m + lo, m + hi]; likewise for v. A cell is one (I, J) interval pair times
// one global M pixel (K, L). With A_Im = integral of phi(x - m) over interval I (grid units),
// the cell's weight is Eq. 11 integrated over the cell with the geometric term cancelled:
//   w(I, J, K, L) = sum_m sum_n A_Im A_Jn E+_mn(K - offsetS(m), L - offsetT(n)),
// (for bellq every A is 1/2: the paper's 1/4 sum over the four overlapping views), where E+ is
// the proposal coefficient: the mean over R, G, B of max(E, 0). With no negative coefficients
// and a grey light field the proposal is exactly the emission density.
//
// The 4D table is stored factored, as the paper does: P(I), P(J | I), P(K | I, J), P(L | I, J, K),
// each conditional a small distribution (distribution.h) looked up by binary search, by the
// pre-inverted (guide) table or by an alias table, one uniform number per level. Only the
// union of the overlapping views' windows is stored per (I, J) block, so memory is about
// (Nu + 1)(Nv + 1)(W + 2 sw)(H + 2 sh) cells for bellq, whatever the global M size.
//
// Inside a cell, two ways (CellSampling):
//   Uniform (the paper): a uniform point of the cell; the photon's power is density / pdf.
//   Exact: the mixture of the overlapping basis functions: a view (m, n) by its weight
//     A_Im A_Jn E+_mn, u by inverting phi's antiderivative on the interval, v likewise, (s, t)
//     uniform in the pixel. The pdf is then exactly sum phi_m phi_n E+_mn / normaliser, so with
//     no negative coefficients (and grey light) every photon carries the same power, the
//     Eq. 10 flux. With negative coefficients the proposal (positive parts) dominates the
//     clamped reconstruction and the power is max(0, reconstruction) / proposal: unbiased for the
//     clamped light field, with a spread of photon powers.
//
// Two table layouts (TableLayout) hold the same exact distribution:
//   Cells (the paper's, above): the factored 4D cell table, 8 bytes per cell for the cumulative
//     table and 4 or 8 more for the lookup, plus the proposal E+ per view pixel (4 bytes).
//   Views (the default for exact cell sampling): the mixture sampled in the other order. A view
//     (m, n) by (integral phi)^2 M_mn (M_mn = sum of the view's E+), u and v from phi_m and phi_n
//     on their whole support, a block of kViewBlock pixels of one of the view's rows by its sum of
//     E+ (one distribution over all the view's blocks, the chosen lookup), the pixel of the block
//     by E+ read from the coefficients themselves, (s, t) uniform in the pixel. Its density is
//     sum_mn phi_m phi_n E+_mn / normaliser, exactly the exact cell sampling's, and its pdf is
//     evaluated the same way (from the coefficients). Its tables: 8 bytes per block of pixels
//     with the alias lookup (an alias entry; about 1 byte a cell at the paper's size), 8 per view;
//     a cumulative table (8 bytes an entry) and a guide table (4) instead for the others; no
//     proposal copy. Photons emitted in batches (sample(span, span)) go through the levels as a
//     software pipeline, each level prefetching the next one's table entry and coefficients a few
//     photons ahead, so the cache misses of one photon overlap the others' arithmetic.
//
// Measures. pdf4 is the density in du dv ds dt (m^-4). A ray leaving S at o with direction w
// has pdf (area on S x solid angle) = pdf4 * R^3 / d, R the distance from S to M along the ray.
// power is the flux estimate of one sample (W): emit N photons with power / N each.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "luxfield/lightfield/lightfield.h"
#include "luxfield/sampling/distribution.h"
#include "luxfield/util/buffer.h"
#include "luxfield/util/math.h"
#include "luxfield/util/warp.h"

namespace luxfield {

enum class CellSampling { Uniform, Exact };
std::string toString(CellSampling c);
CellSampling parseCellSampling(const std::string& s);  // "uniform", "exact"

struct EmissionSample {
  TwoPlaneRay ray;  // (u, v) on S, (s, t) on M
  Vec3 origin;      // on S, luminaire frame (metres)
  Vec3 direction;   // unit
  Color power{};    // W (per channel): flux estimate of this one sample
  // The same for the signed reconstruction (not clamped, not scaled): its expectation is the
  // Eq. 10 flux of any region of rays, so integrals of the light field (a far field, a
  // projection) are estimated from it and clamped only after integration.
  Color signedPower{};
  double pdf4 = 0;  // du dv ds dt
  double pdf = 0;   // area on S x solid angle
};

enum class TableLayout { Views, Cells };
std::string toString(TableLayout l);
TableLayout parseTableLayout(const std::string& s);  // "views", "cells"

struct SamplerOptions {
  Lookup lookup = Lookup::Alias;
  CellSampling cell = CellSampling::Exact;
  // Uniform cell sampling always uses the cell table; exact cell sampling either.
  TableLayout layout = TableLayout::Views;
};

// Pixels per block of a view row in the views layout's lowest table.
constexpr int kViewBlock = 8;

// Whether the file starts as a luxfield emission table does (its magic), whatever its state.
bool isEmissionTableFile(const std::filesystem::path& path);

// Where a light field's table is kept unless told otherwise: beside it, FILE.sampler.
inline std::filesystem::path defaultTablePath(const std::filesystem::path& lightField) {
  return std::filesystem::path(lightField.string() + ".sampler");
}

class EmissionSampler {
 public:
  // Builds the table (in parallel). The light field must outlive the sampler.
  EmissionSampler(const LightField& lf, SamplerOptions options = {});

  // The table beside a light field file: loaded when it exists and its key matches the light
  // field's data and the lookup, otherwise built and (when the folder is writable) saved there
  // atomically. `status` says which happened.
  static EmissionSampler open(const LightField& lf, const std::filesystem::path& tablePath,
                              SamplerOptions options, std::string* status = nullptr);
  void save(const std::filesystem::path& path) const;
  // Empty when the file is missing; fails clearly when it is malformed or damaged (every count,
  // value range and index is validated, then a checksum of the contents; open() rebuilds such a
  // table). `stale` tells whether a file was rejected because its key, lookup or version differ.
  static std::optional<EmissionSampler> load(const LightField& lf,
                                             const std::filesystem::path& path,
                                             SamplerOptions options, bool* stale = nullptr);
  // A 64-bit hash of the light field's header and data (the table's key).
  static uint64_t dataKey(const LightField& lf);

  // From 4 uniform numbers in [0, 1). Photons outside any cell (an all-zero light field) get
  // zero power.
  EmissionSample sample(const Uniform4& u) const;
  // The same for many photons at once: out[i] = sample(u[i]) exactly, faster (the views layout
  // overlaps the photons' memory accesses). out.size() must equal u.size().
  void sample(std::span<const Uniform4> u, std::span<EmissionSample> out) const;
  // Uniform cell sampling only (the exact one mixes views): the numbers that sample() maps to
  // this ray, for binary and inverted lookups. Empty outside the table's support.
  std::optional<Uniform4> invert(const TwoPlaneRay& r) const;

  // A point of S by the emission's position marginal (for light sampling towards a given point:
  // next-event estimation), sum_mn phi_m phi_n M_mn / normaliser with M_mn = sum over the view's
  // pixels of E+: the same (I, J) tables, then the view mixture and phi's inverse antiderivative.
  // pdfArea is per m^2 of S. Exact whatever the cell sampling.
  struct PositionSample {
    double u = 0, v = 0, pdfArea = 0;
  };
  PositionSample samplePosition(const Uniform3& u) const;
  double positionPdf(double u, double v) const;
  // A point of S for light arriving at x (luminaire frame, beyond S): half the time by the
  // views' coefficients in the pixels that the lines from their filter centres to x cross
  // (view (m, n) by E+_mn there, then phi_m phi_n), half by the position marginal above, which
  // keeps the density positive wherever light can come from. O(views) per call.
  PositionSample samplePositionTowards(Vec3 x, const Uniform3& u) const;
  double positionPdfTowards(Vec3 x, double u, double v) const;

  double pdf4(const TwoPlaneRay& r) const;
  double pdf(Vec3 origin, Vec3 direction) const;  // area on S x solid angle

  // The integral of the proposal (W): the Eq. 10 flux of the positive parts (mean of RGB).
  double proposalFlux() const { return proposalFlux_; }
  // Photons carry the measured (Eq. 10) flux. With negative coefficients the clamped
  // reconstruction that photons are drawn from holds more flux than Eq. 10 (the clamp removes
  // negative light); every photon's power is scaled by fluxScale = Eq. 10 / clamped per channel
  // (clamped estimated at build by 2^18 points of the R4 sequence), so emitted powers sum to the
  // Eq. 10 flux in expectation. Without negative coefficients the scale is 1 and nothing is
  // estimated.
  const Color& clampedFlux() const { return clampedFlux_; }
  const Color& fluxScale() const { return fluxScale_; }
  // Cell probability (grid interval I, J; global pixel K, L), for tests.
  double cellProbability(int I, int J, int K, int L) const;
  int intervalsU() const { return NI_; }
  int intervalsV() const { return NJ_; }
  double intervalStartU(int I) const;  // a_I in grid units
  double intervalStartV(int J) const;
  // The 4D cells the distribution is defined on (those the cell table stores).
  size_t cellCount() const { return offset3_.empty() ? 0 : offset3_.back(); }
  size_t memoryBytes() const;
  double buildSeconds() const { return buildSeconds_; }
  uint64_t key() const {
    if (key_ == 0) key_ = dataKey(*lf_);
    return key_;
  }
  const SamplerOptions& options() const { return options_; }
  const LightField& lightField() const { return *lf_; }

 private:
  struct Level {
    Buffer<double>
        cdf;  // the cells layout's every level; the views layout's binary and inverted lookups
    Buffer<AliasEntry> alias;  // alias lookup
    Buffer<uint32_t> guide;    // inverted lookup
  };
  struct Overlap {
    int view;
    double area;  // A: integral of phi over the interval, grid units
    int offset;   // the view's window offset on M along the axis (offsetS or offsetT)
  };
  EmissionSampler(const LightField& lf, SamplerOptions options, bool build);
  bool views() const { return options_.layout == TableLayout::Views; }
  void layout();
  // The views layout: its tables, its batched sampling (emission_views.cpp).
  void buildViewTables();
  static void blockSums(const LightField& lf, int m, int n, int j, int blocks, double* out);
  void sampleViews(std::span<const Uniform4> u, std::span<EmissionSample> out) const;
  template <typename Pixels>
  void sampleViewsWith(const Pixels& pixels, std::span<const Uniform4> u,
                       std::span<EmissionSample> out) const;
  // That sampling's software pipeline over photons: four stages, each prefetching for the next
  // (emission_views.cpp).
  template <typename Pixels>
  struct ViewsPipeline;
  // E+ of a coefficient: the mean of its clamped channels.
  static double positivePart(const Color& e) { return positiveSum(e) / 3; }
  // Three times that: the views layout's weights, pdf and totalWeight_ (three times the cell
  // table's) all take the sum, which spares a division a coefficient read.
  static double positiveSum(const Color& e) { return positiveSum(e.r, e.g, e.b); }
  static double positiveSum(double r, double g, double b) {
#if defined(__SSE2__)
    // maxsd: the same values as std::max(0.0, x) (0 for NaN and -0), without the branch on each
    // channel's sign that the compiler makes of std::max.
    const __m128d zero = _mm_setzero_pd();
    const double pr = _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(r), zero)),
                 pg = _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(g), zero));
    return pr + pg + _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(b), zero));
#else
    return std::max(0.0, r) + std::max(0.0, g) + std::max(0.0, b);
#endif
  }
  // totalWeight_ over the proposal's Eq. 10 weight (the integral of E+ in grid units): 3 for the
  // views layout's sums, 1 for the cell table's means.
  double weightScale() const { return views() ? 3.0 : 1.0; }
  // phi and its antiderivative in flat arrays (the sampler evaluates them several times a photon):
  // the same values as the basis's PiecewisePolynomial to rounding.
  struct FlatPhi {
    std::vector<double> breaks, value,
        integral;  // per piece: C value and C + 1 antiderivative coefficients
    int C = 0, pieces = 0;
    double lo = 0, hi = 0, total = 0;
    // When the breaks lie on a uniform grid (every basis here: bellq's on multiples of 1/2), the
    // pieces are that grid's cells (a polynomial re-expanded about each cell's start), found by
    // one multiplication; 0 otherwise.
    double inverseCellWidth = 0;
    void build(const PiecewisePolynomial& phi);
    int piece(double x) const {  // -1 outside [lo, hi)
      if (!(x >= lo && x < hi)) return -1;
      if (inverseCellWidth > 0)
        return std::min(pieces - 1, static_cast<int>((x - lo) * inverseCellWidth));
      // The breaks below x counted without a branch on each (x falls in any piece alike, so a
      // scan that stops at the first break above x mispredicts about once a call).
      int i = 0;
      for (size_t j = 1; j + 1 < breaks.size(); ++j) i += x >= breaks[j];
      return i;
    }
    double operator()(double x) const {
      const int i = piece(x);
      if (i < 0) return 0;
      const double t = x - breaks[static_cast<size_t>(i)],
                   *c = &value[static_cast<size_t>(i) * static_cast<size_t>(C)];
      if (C == 3) return c[0] + t * (c[1] + t * c[2]);  // the quadratic bases, unrolled
      double v = 0;
      for (int k = C; k-- > 0;) v = v * t + c[k];
      return v;
    }
    // phi(x) and its integral up to x.
    void both(double x, double& v, double& F) const;
    // x in [a, b] with the integral of phi up to x = target (Newton inside a bisection bracket).
    double solve(double target, double a, double b, double start) const;
    // The same by one Newton step on piece p without a bracket, for a start close to the root in
    // a part of the piece where phi is well above 0 (the inverse table's inner intervals).
    double newtonOnPiece(int p, double target, double a, double b, double x) const {
      const size_t c = static_cast<size_t>(C), pi = static_cast<size_t>(p);
      const double t = x - breaks[pi], *v = &value[pi * c], *A = &integral[pi * (c + 1)];
      double slope = 0, g = 0;
      if (c == 3) {  // the quadratic bases, unrolled
        slope = v[0] + t * (v[1] + t * v[2]);
        g = A[1] + t * (A[2] + t * A[3]);
      } else {
        for (size_t k = c; k-- > 0;) {
          slope = slope * t + v[k];
          g = g * t + A[k + 1];
        }
      }
      return std::clamp(x - (A[0] + g * t - target) / slope, a, b);
    }
  };
  FlatPhi phi_;
  // phi's inverse antiderivative at kInverseNodes levels r = i / (kInverseNodes - 1): x and
  // dx / dr / (kInverseNodes - 1) (0 where phi vanishes).
  static constexpr size_t kInverseNodes = 1025;
  struct InverseNode {
    double x, slope;
  };
  std::vector<InverseNode> inverseNodes_;
  // Per interval of that table: the piece of phi it lies in, where one Newton step from the
  // Hermite start reaches what the bracketed solve reaches (checked when the table is built); -1
  // where not (an interval across a break, or where phi vanishes at an end).
  std::vector<int> inversePiece_;
  // The inverse table's interval of r, its ends and the Hermite start for the Newton step.
  struct InverseStart {
    size_t interval;
    double a, b, x;
  };
  // The interval of r and its position t in it.
  static size_t inverseInterval(double r, double& t) {
    constexpr int64_t n = kInverseNodes - 1;
    const double scaled = r * static_cast<double>(n);
    const int64_t i =
        std::clamp(static_cast<int64_t>(scaled), int64_t{0}, n - 1);  // signed: one instruction
    t = scaled - static_cast<double>(i);
    return static_cast<size_t>(i);
  }
  // Cubic Hermite in r (the inverse's slope is total / phi at the nodes).
  static double hermite(const InverseNode& a, const InverseNode& b, double t) {
    const double s = 1 - t;
    return a.x + t * t * (3 - 2 * t) * (b.x - a.x) + t * s * (s * a.slope - t * b.slope);
  }
  InverseStart inverseStart(double r) const {
    double t = 0;
    const size_t i = inverseInterval(r, t);
    const InverseNode& a = inverseNodes_[i];
    const InverseNode& b = inverseNodes_[i + 1];
    // Linear where phi vanishes at a node.
    if (!(a.slope > 0 && b.slope > 0)) return {i, a.x, b.x, a.x + (b.x - a.x) * t};
    return {i, a.x, b.x, hermite(a, b, t)};
  }
  // x in phi's support with (integral of phi up to x) = r * integral phi: one Newton step from
  // the Hermite start where it suffices (there phi is above 0 at both nodes: the start is
  // inverseStart's), otherwise the bracketed solve.
  double inversePhi(double r) const {
    double t = 0;
    const size_t i = inverseInterval(r, t);
    if (const int p = inversePiece_[i]; p >= 0) {
      const InverseNode& a = inverseNodes_[i];
      const InverseNode& b = inverseNodes_[i + 1];
      return phi_.newtonOnPiece(p, r * phi_.total, a.x, b.x, hermite(a, b, t));
    }
    const InverseStart s = inverseStart(r);
    return phi_.solve(r * phi_.total, s.a, s.b, s.x);
  }
  int rowBlocks_ = 0;  // blocks per view row (views layout)
  // Finishes a photon at grid point (gu, gv) of S intervals (I, J), global pixel (K, L) + (rs, rt).
  void finish(int I, int J, double gu, double gv, int K, int L, double rs, double rt,
              EmissionSample& out) const;
  // The powers, origin, direction and solid-angle pdf from the reconstruction and pdf4.
  void completeSample(const Color& rgb, EmissionSample& out) const {
    const LightFieldGeometry& g = lf_->geometry();
    // Flux density sum phi phi E / (du dv), clamped, over the pdf (one division for all six).
    const double scale = out.pdf4 > 0 ? 1 / (g.du * g.dv * out.pdf4) : 0;
    for (size_t c = 0; c < 3; ++c) {
      out.power[c] = fluxScale_[c] * std::max(0.0, rgb[c]) * scale;
      out.signedPower[c] = rgb[c] * scale;
    }
    const Vec3 d(out.ray.s - out.ray.u, out.ray.t - out.ray.v, g.d);
    const double R = length(d), inverseR = 1 / R;
    out.origin = Vec3(out.ray.u, out.ray.v, g.zS);
    out.direction = d * inverseR;
    out.pdf = out.pdf4 * R * R * R / g.d;
  }
  // Calls f(level, offset, size) for every distribution of the tables.
  template <typename F>
  void forEachDistribution(F&& f) const;
  size_t levelEntries(int level) const;   // entries of the level's distributions, all together
  size_t lookupEntries(int level) const;  // entries of the level's lookup table
  bool levelHasLookup(int level) const;
  bool levelHasCumulative(int level) const;
  void computeFluxScale();
  void buildTables();
  std::string validate() const;  // empty when every stored value is in range
  void buildLookup(int level, size_t offset, size_t n);
  DiscreteSample pick(int level, size_t offset, size_t n, double u) const;
  double pmf(int level, size_t offset, uint32_t i) const;
  // sum phi_m phi_n E_mn (RGB) and (when asked) sum phi_m phi_n E+_mn at grid point (gu, gv),
  // global pixel (K, L).
  void evaluate(int I, int J, int K, int L, double gu, double gv, Color& rgb,
                double* proposal) const;
  double proposalCoefficient(int m, int n, int K, int L) const;
  // In interval pair (I, J): one pair of overlapping views chosen with probability
  // A_Im A_Jn weight(m, n) / sum by u, then the grid point from their basis functions on the
  // intervals (by ru, rv); remainder is u's, re-uniformised. Empty when every weight is 0.
  struct MixturePick {
    double gu, gv, remainder;
  };
  template <typename Weight>
  std::optional<MixturePick> pickViews(
      int I, int J, Weight&& weight, double u, double ru,
      double rv) const;  // E+ at a global pixel, 0 outside the window
  bool locate(const TwoPlaneRay& r, int& I, int& J, int& K, int& L, double& gu, double& gv) const;

  const LightField* lf_ = nullptr;
  SamplerOptions options_;
  int NI_ = 0, NJ_ = 0;
  double firstU_ = 0, firstV_ = 0;  // a_0, grid units
  std::vector<std::vector<Overlap>> overlapU_, overlapV_;
  std::vector<int> K0_, Ws_, L0_, Hs_;     // per I: first global column and width; per J: rows
  std::vector<size_t> offset2_, offset3_;  // per block I * NJ + J
  std::array<Level, 4> levels_;
  Buffer<float> proposal_;        // E+ per view pixel (view-major like the light field)
  std::vector<double> viewMass_;  // M_mn = sum of E+ over the view's pixels
  void computeViewMass();
  void computeViewMassViews();  // the views layout's M_mn, as buildViewTables sums them
  // E+_mn in the pixel the line from view (m, n)'s centre to x crosses, for every view; returns the
  // sum.
  double towardsWeights(Vec3 x, std::vector<double>& w) const;
  // E+ box-filtered over the pixels the line to a point sweeps while the filter position moves
  // one grid step either way (half-widths |sw|, |sh|): the weights of light sampling towards a
  // point.
  void computeSweep() const;
  const Buffer<float>& sweep() const;
  mutable Buffer<float> sweep_;  // computed when first needed (light sampling towards a point)
  mutable std::unique_ptr<std::once_flag> sweepOnce_ = std::make_unique<std::once_flag>();
  double proposalFlux_ = 0, totalWeight_ = 0;
  Color clampedFlux_{0, 0, 0}, fluxScale_{1, 1, 1};
  double buildSeconds_ = 0;
  mutable uint64_t key_ = 0;  // computed when first needed (saving)
};

}  // namespace luxfield
