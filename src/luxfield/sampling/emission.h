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
// Measures. pdf4 is the density in du dv ds dt (m^-4). A ray leaving S at o with direction w
// has pdf (area on S x solid angle) = pdf4 * R^3 / d, R the distance from S to M along the ray.
// power is the flux estimate of one sample (W): emit N photons with power / N each.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "luxfield/util/warp.h"
#include "luxfield/lightfield/lightfield.h"
#include "luxfield/sampling/distribution.h"
#include "luxfield/util/buffer.h"
#include "luxfield/util/math.h"

namespace luxfield {

enum class CellSampling { Uniform, Exact };
std::string toString(CellSampling c);
CellSampling parseCellSampling(const std::string& s);  // "uniform", "exact"

struct EmissionSample {
  TwoPlaneRay ray;                  // (u, v) on S, (s, t) on M
  Vec3 origin;                      // on S, luminaire frame (metres)
  Vec3 direction;                   // unit
  Color power{};    // W (per channel): flux estimate of this one sample
  // The same for the signed reconstruction (not clamped, not scaled): its expectation is the
  // Eq. 10 flux of any region of rays, so integrals of the light field (a far field, a
  // projection) are estimated from it and clamped only after integration.
  Color signedPower{};
  double pdf4 = 0;                  // du dv ds dt
  double pdf = 0;                   // area on S x solid angle
};

struct SamplerOptions {
  Lookup lookup = Lookup::Alias;
  CellSampling cell = CellSampling::Exact;
};

// Whether the file starts as a luxfield emission table does (its magic), whatever its state.
bool isEmissionTableFile(const std::filesystem::path& path);

class EmissionSampler {
 public:
  // Builds the table (in parallel). The light field must outlive the sampler.
  EmissionSampler(const LightField& lf, SamplerOptions options = {});

  // The table beside a light field file: loaded when it exists and its key matches the light
  // field's data and the lookup, otherwise built and (when the folder is writable) saved there
  // atomically. `status` says which happened.
  static EmissionSampler open(const LightField& lf, const std::filesystem::path& tablePath, SamplerOptions options,
                              std::string* status = nullptr);
  void save(const std::filesystem::path& path) const;
  // Empty when the file is missing; fails clearly when it is malformed or damaged (every count,
  // value range and index is validated, then a checksum of the contents; open() rebuilds such a
  // table). `stale` tells whether a file was rejected because its key, lookup or version differ.
  static std::optional<EmissionSampler> load(const LightField& lf, const std::filesystem::path& path,
                                             SamplerOptions options, bool* stale = nullptr);
  // A 64-bit hash of the light field's header and data (the table's key).
  static uint64_t dataKey(const LightField& lf);

  // From 4 uniform numbers in [0, 1). Photons outside any cell (an all-zero light field) get
  // zero power.
  EmissionSample sample(const Uniform4& u) const;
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
  // Eq. 10 flux in expectation. Without negative coefficients the scale is 1 and nothing is estimated.
  const Color& clampedFlux() const { return clampedFlux_; }
  const Color& fluxScale() const { return fluxScale_; }
  // Cell probability (grid interval I, J; global pixel K, L), for tests.
  double cellProbability(int I, int J, int K, int L) const;
  int intervalsU() const { return NI_; }
  int intervalsV() const { return NJ_; }
  double intervalStartU(int I) const;  // a_I in grid units
  double intervalStartV(int J) const;
  size_t cellCount() const { return levels_[3].cdf.size(); }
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
    Buffer<double> cdf;
    Buffer<float> probability;  // alias only
    Buffer<uint32_t> table;     // guide or alias
  };
  struct Overlap {
    int view;
    double area;  // A: integral of phi over the interval, grid units
  };
  EmissionSampler(const LightField& lf, SamplerOptions options, bool build);
  void layout();
  void computeFluxScale();
  void buildTables();
  std::string validate() const;  // empty when every stored value is in range
  void buildLookup(int level, size_t offset, size_t n);
  DiscreteSample pick(int level, size_t offset, size_t n, double u) const;
  double pmf(int level, size_t offset, uint32_t i) const;
  // sum phi_m phi_n E_mn (RGB) and (when asked) sum phi_m phi_n E+_mn at grid point (gu, gv), global pixel (K, L).
  void evaluate(int I, int J, int K, int L, double gu, double gv, Color& rgb, double* proposal) const;
  double proposalCoefficient(int m, int n, int K, int L) const;
  // In interval pair (I, J): one pair of overlapping views chosen with probability
  // A_Im A_Jn weight(m, n) / sum by u, then the grid point from their basis functions on the
  // intervals (by ru, rv); remainder is u's, re-uniformised. Empty when every weight is 0.
  struct MixturePick {
    double gu, gv, remainder;
  };
  template <typename Weight>
  std::optional<MixturePick> pickViews(int I, int J, Weight&& weight, double u, double ru, double rv) const;  // E+ at a global pixel, 0 outside the window
  bool locate(const TwoPlaneRay& r, int& I, int& J, int& K, int& L, double& gu, double& gv) const;

  const LightField* lf_ = nullptr;
  SamplerOptions options_;
  int NI_ = 0, NJ_ = 0;
  double firstU_ = 0, firstV_ = 0;  // a_0, grid units
  std::vector<std::vector<Overlap>> overlapU_, overlapV_;
  std::vector<int> K0_, Ws_, L0_, Hs_;      // per I: first global column and width; per J: rows
  std::vector<size_t> offset2_, offset3_;   // per block I * NJ + J
  std::array<Level, 4> levels_;
  Buffer<float> proposal_;                  // E+ per view pixel (view-major like the light field)
  std::vector<double> viewMass_;            // M_mn = sum of E+ over the view's pixels
  void computeViewMass();
  // E+_mn in the pixel the line from view (m, n)'s centre to x crosses, for every view; returns the sum.
  double towardsWeights(Vec3 x, std::vector<double>& w) const;
  // E+ box-filtered over the pixels the line to a point sweeps while the filter position moves
  // one grid step either way (half-widths |sw|, |sh|): the weights of light sampling towards a point.
  void computeSweep();
  Buffer<float> sweep_;
  double proposalFlux_ = 0, totalWeight_ = 0;
  Color clampedFlux_{0, 0, 0}, fluxScale_{1, 1, 1};
  double buildSeconds_ = 0;
  mutable uint64_t key_ = 0;  // computed when first needed (saving)
};

}  // namespace luxfield
