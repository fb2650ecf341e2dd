// The views layout of the emission sampler (emission.h): its tables and its batched sampling.
//
// Levels: 0 the views (weights M_mn, the chosen lookup), 1 the blocks of kViewBlock pixels of
// each view's rows, all rows of a view in one distribution (their sums of E+, the chosen lookup;
// an alias lookup reads one 8-byte entry, one cache line), then the pixel of the block by E+ read
// from the coefficients. A batch runs each photon through four stages, each prefetching what the
// next will read, as a software pipeline over the photons (sampleViewsWith), so that the misses of
// one photon overlap the arithmetic of the others.
#include <algorithm>
#include <cmath>

#include "luxfield/sampling/emission.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"

namespace luxfield {

namespace {

inline void prefetch(const void* p) { __builtin_prefetch(p, 0, 3); }
// Every cache line of a pixel (a 12-byte float pixel spans two lines one time in eight, and a
// miss on its second line costs what the prefetch of the first saved): its first and last byte.
template <size_t kBytes>
inline void prefetchPixel(const void* p) {
  prefetch(p);
  if constexpr (kBytes > 1) prefetch(static_cast<const char*>(p) + kBytes - 1);
}

// floor(i / n) for i, n below 2^40 from n's reciprocal: (i + 1/2) / n lies at least 1 / (2 n) from
// an integer, far beyond the product's rounding (an integer division takes tens of cycles). Through
// int64, which x86-64 converts to and from double in one instruction (uint64 takes several).
inline size_t quotient(size_t i, double reciprocal) {
  return static_cast<size_t>(
      static_cast<int64_t>((static_cast<double>(static_cast<int64_t>(i)) + 0.5) * reciprocal));
}
// floor(x) for x >= 0 below 2^31 (std::floor is a call without SSE 4.1), clamped to [0, n - 1].
inline int floorIndex(double x, int n) {
  return std::min(n - 1, static_cast<int>(std::max(0.0, x)));
}

}  // namespace

// The sums of E+ (3 E+: positiveSum) over the blocks of row j of view (m, n), in the order
// sampling reads them.
void EmissionSampler::blockSums(const LightField& lf, int m, int n, int j, int blocks,
                                double* out) {
  const int W = lf.geometry().W;
  for (int b = 0; b < blocks; ++b) {
    double sum = 0;
    for (int k = b * kViewBlock; k < std::min(W, (b + 1) * kViewBlock); ++k)
      sum += positiveSum(lf.E(m, n, k, j));
    out[b] = sum;
  }
}

void EmissionSampler::buildViewTables() {
  const LightFieldGeometry& g = lf_->geometry();
  const size_t blocks = static_cast<size_t>(rowBlocks_),
               perView = static_cast<size_t>(g.H) * blocks;
  const bool alias = options_.lookup == Lookup::Alias;
  viewMass_.assign(g.viewCount(), 0.0);
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t vi) {
    const size_t v = static_cast<size_t>(vi);
    const int m = static_cast<int>(v % static_cast<size_t>(g.Nu)),
              n = static_cast<int>(v / static_cast<size_t>(g.Nu));
    thread_local std::vector<double> sums;
    sums.resize(perView);
    for (int j = 0; j < g.H; ++j)
      blockSums(*lf_, m, n, j, rowBlocks_, &sums[static_cast<size_t>(j) * blocks]);
    if (alias) {
      viewMass_[v] = buildAliasFromWeights(
          sums, std::span<AliasEntry>(&levels_[1].alias[v * perView], perView));
    } else {
      viewMass_[v] =
          buildCumulative(sums, std::span<double>(&levels_[1].cdf[v * perView], perView));
      buildLookup(1, v * perView, perView);
    }
  });
  double mass = 0;
  if (alias) {
    mass = buildAliasFromWeights(viewMass_,
                                 std::span<AliasEntry>(levels_[0].alias.data(), g.viewCount()));
  } else {
    mass = buildCumulative(viewMass_, std::span<double>(levels_[0].cdf.data(), g.viewCount()));
    buildLookup(0, 0, g.viewCount());
  }
  const double phiIntegral = lf_->basis().primal.function().integral();
  totalWeight_ = phiIntegral * phiIntegral * mass;
  proposalFlux_ = totalWeight_ * g.ds * g.dt / weightScale();
}

namespace {

// The coefficients by their index, read as LightField::coefficient() reads them, without its
// dispatch on the storage: float32, half, and the rest (signed RGBE) through the light field.
struct FloatPixels {
  static constexpr size_t kBytes = 12;  // stored bytes a pixel
  const float* data;
  Color operator()(size_t i) const {
    const float* p = data + 3 * i;
    return {p[0], p[1], p[2]};
  }
  const void* address(size_t i) const { return data + 3 * i; }
};
struct HalfPixels {
  static constexpr size_t kBytes = 6;
  const uint16_t* data;
  double scale;
  Color operator()(size_t i) const {
    const uint16_t* h = data + 3 * i;
    return {halfToFloat(h[0]) * scale, halfToFloat(h[1]) * scale, halfToFloat(h[2]) * scale};
  }
  const void* address(size_t i) const { return data + 3 * i; }
};
struct StoredPixels {
  static constexpr size_t kBytes = 4;  // signed RGBE, the storage left
  const LightField* lf;
  Color operator()(size_t i) const { return lf->coefficient(i); }
  const void* address(size_t i) const { return lf->address(i); }
};

}  // namespace

void EmissionSampler::sampleViews(std::span<const Uniform4> u,
                                  std::span<EmissionSample> out) const {
  if (const float* f = lf_->floatData()) return sampleViewsWith(FloatPixels{f}, u, out);
  if (const uint16_t* h = lf_->halfData())
    return sampleViewsWith(HalfPixels{h, lf_->halfScale()}, u, out);
  sampleViewsWith(StoredPixels{lf_}, u, out);
}

template <typename Pixels>
struct EmissionSampler::ViewsPipeline {
  // The overlapping views along each axis with light at the photon, kept in the state for the
  // last stage (more than kMost along an axis: the general finish()).
  static constexpr size_t kMost = 4;
  struct State {
    size_t view, pixel;  // the chosen view and the index of its chosen pixel's coefficient
    int m, n, j, k, K, L, I, J;
    double r1, rs, gu, gv;
    bool alive, general;
    uint32_t nu, nv;
    double wu[kMost], wv[kMost];       // phi_m(gu), phi_n(gv)
    size_t column[kMost], row[kMost];  // coefficient index = row[b] + column[a]
  };

  const EmissionSampler& es;
  const Pixels& pixels;
  std::span<const Uniform4> u;
  std::span<EmissionSample> out;
  const LightFieldGeometry& g;
  const size_t blocks, perView, views, W, viewPixels, viewRow;
  const int64_t perViewLast;
  const double perViewReal, reciprocalNu, reciprocalBlocks, u0, v0, s0, t0, pdfScale;
  const Level &l0, &l1;
  const Lookup lookup;

  ViewsPipeline(const EmissionSampler& sampler, const Pixels& p, std::span<const Uniform4> uniforms,
                std::span<EmissionSample> emitted)
      : es(sampler),
        pixels(p),
        u(uniforms),
        out(emitted),
        g(sampler.lf_->geometry()),
        blocks(static_cast<size_t>(sampler.rowBlocks_)),
        perView(static_cast<size_t>(g.H) * blocks),
        views(g.viewCount()),
        W(static_cast<size_t>(g.W)),
        viewPixels(g.pixelsPerView()),
        viewRow(static_cast<size_t>(g.Nu) * viewPixels),
        perViewLast(static_cast<int64_t>(perView) - 1),
        perViewReal(static_cast<double>(perViewLast + 1)),
        reciprocalNu(1.0 / g.Nu),
        reciprocalBlocks(1.0 / static_cast<double>(blocks)),
        u0(g.uView(0)),
        v0(g.vView(0)),
        s0(g.s0()),
        t0(g.t0()),
        pdfScale(1 / (sampler.totalWeight_ * g.du * g.dv * g.ds * g.dt)),
        l0(sampler.levels_[0]),
        l1(sampler.levels_[1]),
        lookup(sampler.options_.lookup) {}

  // 1. The view; prefetch the entry of its block table that the block lookup starts from; the
  //    point of S from phi_m and phi_n while it is in flight.
  void viewStage(State& s, size_t p) const {
    const Uniform4& x = u[p];
    s.alive = es.totalWeight_ > 0;
    if (!s.alive) {
      out[p] = EmissionSample{};
      return;
    }
    const DiscreteSample sv =
        lookup == Lookup::Alias
            ? sampleAlias(std::span<const AliasEntry>(l0.alias.data(), views), x[0])
            : es.pick(0, 0, views, x[0]);
    s.view = sv.index;
    s.n = static_cast<int>(quotient(s.view, reciprocalNu));
    s.m = static_cast<int>(s.view) - s.n * g.Nu;
    const size_t slot =
        s.view * perView +
        static_cast<size_t>(std::min(perViewLast, static_cast<int64_t>(x[1] * perViewReal)));
    if (lookup == Lookup::Alias)
      prefetch(&l1.alias[slot]);
    else
      prefetch(&l1.cdf[slot]);
    if (lookup == Lookup::Inverted) prefetch(&l1.guide[slot]);
    s.gu = s.m + es.inversePhi(sv.remainder);
    s.gv = s.n + es.inversePhi(x[2]);
    s.I = floorIndex(s.gu - es.firstU_, es.NI_);
    s.J = floorIndex(s.gv - es.firstV_, es.NJ_);
  }

  // 2. The block (a row and a block of it); prefetch its coefficients.
  void blockStage(State& s, size_t p) const {
    if (!s.alive) return;
    const DiscreteSample sb =
        lookup == Lookup::Alias
            ? sampleAlias(std::span<const AliasEntry>(&l1.alias[s.view * perView], perView),
                          u[p][1])
            : es.pick(1, s.view * perView, perView, u[p][1]);
    const size_t row = quotient(sb.index, reciprocalBlocks);
    s.j = static_cast<int>(row);
    s.k = static_cast<int>(sb.index - row * blocks) * kViewBlock;
    s.r1 = sb.remainder;
    s.pixel = s.view * viewPixels + row * W + static_cast<size_t>(s.k);
    // Every line of the block's coefficients (8 float pixels, 96 bytes, span two or three), by its
    // first byte, the byte 64 on where that is inside it, and its last byte, without a loop.
    const char* first = static_cast<const char*>(pixels.address(s.pixel));
    const size_t bytes = Pixels::kBytes * static_cast<size_t>(std::min(g.W - s.k, kViewBlock));
    prefetch(first);
    if constexpr (Pixels::kBytes * kViewBlock > 64)
      prefetch(first + std::min<size_t>(64, bytes - 1));
    prefetch(first + bytes - 1);
  }

  // Per overlapping view along an axis with light at the photon: phi's weight, and its part of
  // the coefficient's index (row[b] + column[a]).
  uint32_t weigh(const std::vector<Overlap>& overlaps, int at, int size, double g0,
                 size_t viewStride, size_t pixelStride, double* w, size_t* index) const {
    uint32_t count = 0;
    for (const Overlap& o : overlaps) {
      const int local = at - o.offset;
      if (local < 0 || local >= size) continue;
      const double weight = es.phi_(g0 - o.view);
      if (weight == 0) continue;
      w[count] = weight;
      index[count++] =
          static_cast<size_t>(o.view) * viewStride + static_cast<size_t>(local) * pixelStride;
    }
    return count;
  }

  // 3. The pixel of the block by its E+; prefetch the coefficients of every view that overlaps
  //    there.
  void pixelStage(State& s, size_t p) const {
    if (!s.alive) return;
    // The first pixel whose running sum exceeds the target (it has light, since the sum before
    // it did not), counted without a branch per pixel.
    double e[kViewBlock], cum[kViewBlock], total = 0;
    const int pixelCount = std::min(g.W - s.k, kViewBlock);
    for (int k = 0; k < pixelCount; ++k)
      cum[k] = (total += (e[k] = positiveSum(pixels(s.pixel + static_cast<size_t>(k)))));
    if (!(total > 0)) {  // only a damaged table leads here
      s.alive = false;
      out[p] = EmissionSample{};
      return;
    }
    const double target = s.r1 * total;
    int k = 0;
    for (int q = 0; q + 1 < pixelCount; ++q) k += cum[q] <= target;
    while (!(e[k] > 0)) --k;  // the last pixel with light (target at the block's very end)
    s.rs = clampRemainder((target - (k > 0 ? cum[k - 1] : 0.0)) / e[k]);
    s.K = s.k + k + g.offsetS(s.m);
    s.L = s.j + g.offsetT(s.n);
    const std::vector<Overlap>& overlapsU = es.overlapU_[static_cast<size_t>(s.I)];
    const std::vector<Overlap>& overlapsV = es.overlapV_[static_cast<size_t>(s.J)];
    s.general = overlapsU.size() > kMost || overlapsV.size() > kMost;
    if (s.general) return;
    s.nv = weigh(overlapsV, s.L, g.H, s.gv, viewRow, W, s.wv, s.row);
    s.nu = weigh(overlapsU, s.K, g.W, s.gu, viewPixels, 1, s.wu, s.column);
    for (uint32_t a = 0; a < s.nu; ++a)
      for (uint32_t b = 0; b < s.nv; ++b)
        prefetchPixel<Pixels::kBytes>(pixels.address(s.row[b] + s.column[a]));
  }

  // 4. The reconstruction sum_mn phi_m phi_n E_mn (RGB and E+, as evaluate() sums it), its pdf and
  //    the photon.
  void photonStage(const State& s, size_t p) const {
    if (!s.alive) return;
    const double rt = u[p][3];
    EmissionSample& o = out[p];
    if (s.general) return es.finish(s.I, s.J, s.gu, s.gv, s.K, s.L, s.rs, rt, o);
    double r = 0, gr = 0, b = 0, q = 0;
    for (uint32_t c = 0; c < s.nv; ++c)
      for (uint32_t a = 0; a < s.nu; ++a) {
        const double w = s.wu[a] * s.wv[c];
        const Color e = pixels(s.row[c] + s.column[a]);
        r += w * e.r;
        gr += w * e.g;
        b += w * e.b;
        q += w * positiveSum(e);
      }
    o.ray.u = u0 + s.gu * g.du;
    o.ray.v = v0 + s.gv * g.dv;
    o.ray.s = s0 + (s.K + s.rs) * g.ds;
    o.ray.t = t0 + (s.L + rt) * g.dt;
    o.pdf4 = q * pdfScale;
    es.completeSample({r, gr, b}, o);
  }
};

template <typename Pixels>
void EmissionSampler::sampleViewsWith(const Pixels& pixels, std::span<const Uniform4> u,
                                      std::span<EmissionSample> out) const {
  const ViewsPipeline<Pixels> pipe(*this, pixels, u, out);
  using State = typename ViewsPipeline<Pixels>::State;
  // A software pipeline: at step t photon t enters the first stage, and the photons kLag, 2 kLag
  // and 3 kLag steps before it go through the next three, so that every stage's prefetches have
  // kLag photons' work to arrive in and the misses spread evenly over the arithmetic (the stages
  // for a whole group at a time, each prefetching for the next, were 10 % slower: their misses
  // came in bursts that filled the core's miss buffers).
  constexpr size_t kLag = 4, kRing = 16;  // kRing > 3 kLag, a power of 2 (lags 3 to 5 measured
                                          // best, 8 and more 4 % slower)
  State st[kRing];
  for (size_t t = 0; t < u.size() + 3 * kLag; ++t) {
    if (t >= 3 * kLag) pipe.photonStage(st[(t - 3 * kLag) % kRing], t - 3 * kLag);
    if (t >= 2 * kLag && t - 2 * kLag < u.size())
      pipe.pixelStage(st[(t - 2 * kLag) % kRing], t - 2 * kLag);
    if (t >= kLag && t - kLag < u.size()) pipe.blockStage(st[(t - kLag) % kRing], t - kLag);
    if (t < u.size()) pipe.viewStage(st[t % kRing], t);
  }
}

void EmissionSampler::computeViewMassViews() {
  const LightFieldGeometry& g = lf_->geometry();
  viewMass_.assign(g.viewCount(), 0.0);
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t vi) {
    const size_t v = static_cast<size_t>(vi);
    const int m = static_cast<int>(v % static_cast<size_t>(g.Nu)),
              n = static_cast<int>(v / static_cast<size_t>(g.Nu));
    std::vector<double> sums(static_cast<size_t>(rowBlocks_));
    double mass = 0;
    for (int j = 0; j < g.H; ++j) {  // the sums in buildViewTables' order
      blockSums(*lf_, m, n, j, rowBlocks_, sums.data());
      for (double x : sums) mass += x;
    }
    viewMass_[v] = mass;
  });
}

}  // namespace luxfield
