// The views layout of the emission sampler (emission.h): its tables and its batched sampling.
//
// Levels: 0 the views (weights M_mn, the chosen lookup), 1 the rows of each view (their sums of
// E+, the chosen lookup), 2 the blocks of kViewBlock pixels of each row (their sums, binary
// search), then the pixel of the block by E+ read from the coefficients. A batch walks the
// levels for a group of photons at a time; before each level it prefetches, for every photon of
// the group, what that level will read, so the misses of the group overlap.
#include <algorithm>
#include <cmath>

#include "luxfield/sampling/emission.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"

namespace luxfield {

namespace {

constexpr double kOneBelow = 1.0 - 0x1.0p-53;
constexpr size_t kGroup = 32;  // photons in flight: enough misses to cover the memory latency

inline void prefetch(const void* p) { __builtin_prefetch(p, 0, 3); }

// The sums of E+ over the blocks of row j of view (m, n), in the order sampling reads them.
template <typename Positive>
void blockSums(const LightField& lf, int m, int n, int j, int blocks, Positive&& positive, double* out) {
  const int W = lf.geometry().W;
  for (int b = 0; b < blocks; ++b) {
    double sum = 0;
    for (int k = b * kViewBlock; k < std::min(W, (b + 1) * kViewBlock); ++k) sum += positive(lf.E(m, n, k, j));
    out[b] = sum;
  }
}

}  // namespace

void EmissionSampler::buildViewTables() {
  const LightFieldGeometry& g = lf_->geometry();
  const size_t H = static_cast<size_t>(g.H), blocks = static_cast<size_t>(rowBlocks_);
  viewMass_.assign(g.viewCount(), 0.0);
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t vi) {
    const size_t v = static_cast<size_t>(vi);
    const int m = static_cast<int>(v % static_cast<size_t>(g.Nu)), n = static_cast<int>(v / static_cast<size_t>(g.Nu));
    thread_local std::vector<double> rows, sums;
    rows.resize(H);
    sums.resize(blocks);
    for (size_t j = 0; j < H; ++j) {
      blockSums(*lf_, m, n, static_cast<int>(j), rowBlocks_, positivePart, sums.data());
      rows[j] = buildCumulative(sums, std::span<double>(&levels_[2].cdf[(v * H + j) * blocks], blocks));
    }
    viewMass_[v] = buildCumulative(rows, std::span<double>(&levels_[1].cdf[v * H], H));
    buildLookup(1, v * H, H);
  });
  const double mass = buildCumulative(viewMass_, std::span<double>(levels_[0].cdf.data(), g.viewCount()));
  buildLookup(0, 0, g.viewCount());
  const double phiIntegral = lf_->basis().primal.function().integral();
  totalWeight_ = phiIntegral * phiIntegral * mass;
  proposalFlux_ = totalWeight_ * g.ds * g.dt;
}

void EmissionSampler::sampleViews(std::span<const Uniform4> u, std::span<EmissionSample> out) const {
  const LightFieldGeometry& g = lf_->geometry();
  const size_t H = static_cast<size_t>(g.H), blocks = static_cast<size_t>(rowBlocks_), views = g.viewCount();
  const Level &l1 = levels_[1], &l2 = levels_[2];
  struct State {
    int m, n, j, k, K, L, I, J;
    size_t rows, row;
    double r0, r1, r2, rs, gu, gv;
    bool alive;
  };
  State st[kGroup];
  for (size_t base = 0; base < u.size(); base += kGroup) {
    const size_t count = std::min(kGroup, u.size() - base);
    // 1. The view; prefetch the entry of its row table that the row lookup starts from.
    for (size_t i = 0; i < count; ++i) {
      State& s = st[i];
      out[base + i] = EmissionSample{};
      s.alive = totalWeight_ > 0;
      if (!s.alive) continue;
      const DiscreteSample sv = pick(0, 0, views, u[base + i][0]);
      s.m = static_cast<int>(sv.index % static_cast<uint32_t>(g.Nu));
      s.n = static_cast<int>(sv.index / static_cast<uint32_t>(g.Nu));
      s.r0 = sv.remainder;
      s.rows = static_cast<size_t>(sv.index) * H;
      const size_t slot = s.rows + std::min(H - 1, static_cast<size_t>(u[base + i][1] * static_cast<double>(H)));
      if (options_.lookup != Lookup::Alias) prefetch(&l1.cdf[slot]);  // the alias lookup reads no cdf
      if (!l1.table.empty()) prefetch(&l1.table[slot]);
      if (!l1.probability.empty()) prefetch(&l1.probability[slot]);
    }
    // 2. The row; prefetch the row's block table.
    for (size_t i = 0; i < count; ++i) {
      State& s = st[i];
      if (!s.alive) continue;
      const DiscreteSample sj = pick(1, s.rows, H, u[base + i][1]);
      s.j = static_cast<int>(sj.index);
      s.r1 = sj.remainder;
      s.row = (s.rows + sj.index) * blocks;
      for (size_t b = 0; b < blocks; b += 8) prefetch(&l2.cdf[s.row + b]);
      prefetch(&l2.cdf[s.row + blocks - 1]);
    }
    // 3. The block; prefetch its coefficients.
    for (size_t i = 0; i < count; ++i) {
      State& s = st[i];
      if (!s.alive) continue;
      const DiscreteSample sb = sampleBinary(std::span<const double>(&l2.cdf[s.row], blocks), u[base + i][2]);
      s.k = static_cast<int>(sb.index) * kViewBlock;
      s.r2 = sb.remainder;
      prefetch(lf_->address(s.m, s.n, s.k, s.j));
      prefetch(lf_->address(s.m, s.n, std::min(g.W - 1, s.k + kViewBlock - 1), s.j));
    }
    // 4. The pixel of the block by its E+, the point of S from phi_m and phi_n; prefetch the
    //    coefficients of every view that overlaps there.
    for (size_t i = 0; i < count; ++i) {
      State& s = st[i];
      if (!s.alive) continue;
      // The first pixel whose running sum exceeds the target (it has light, since the sum
      // before it did not), counted without a branch per pixel.
      double e[kViewBlock], cum[kViewBlock], total = 0;
      const int end = std::min(g.W, s.k + kViewBlock), pixels = end - s.k;
      for (int k = 0; k < pixels; ++k) cum[k] = (total += (e[k] = positivePart(lf_->E(s.m, s.n, s.k + k, s.j))));
      if (!(total > 0)) {  // only a damaged table leads here
        s.alive = false;
        continue;
      }
      const double target = s.r2 * total;
      int k = 0;
      for (int q = 0; q + 1 < pixels; ++q) k += cum[q] <= target;
      while (!(e[k] > 0)) --k;  // the last pixel with light (target at the block's very end)
      s.rs = std::clamp((target - (k > 0 ? cum[k - 1] : 0.0)) / e[k], 0.0, kOneBelow);
      k += s.k;
      s.K = k + g.offsetS(s.m);
      s.L = s.j + g.offsetT(s.n);
      s.gu = s.m + inversePhi(s.r0);
      s.gv = s.n + inversePhi(s.r1);
      s.I = std::clamp(static_cast<int>(std::floor(s.gu - firstU_)), 0, NI_ - 1);
      s.J = std::clamp(static_cast<int>(std::floor(s.gv - firstV_)), 0, NJ_ - 1);
      for (const Overlap& ov : overlapV_[static_cast<size_t>(s.J)]) {
        const int jj = s.L - g.offsetT(ov.view);
        if (jj < 0 || jj >= g.H) continue;
        for (const Overlap& ou : overlapU_[static_cast<size_t>(s.I)]) {
          const int kk = s.K - g.offsetS(ou.view);
          if (kk >= 0 && kk < g.W) prefetch(lf_->address(ou.view, ov.view, kk, jj));
        }
      }
    }
    // 5. The reconstruction, its pdf and the photon.
    for (size_t i = 0; i < count; ++i) {
      const State& s = st[i];
      if (s.alive) finish(s.I, s.J, s.gu, s.gv, s.K, s.L, s.rs, u[base + i][3], out[base + i]);
    }
  }
}

void EmissionSampler::computeViewMassViews() {
  const LightFieldGeometry& g = lf_->geometry();
  viewMass_.assign(g.viewCount(), 0.0);
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t vi) {
    const size_t v = static_cast<size_t>(vi);
    const int m = static_cast<int>(v % static_cast<size_t>(g.Nu)), n = static_cast<int>(v / static_cast<size_t>(g.Nu));
    std::vector<double> sums(static_cast<size_t>(rowBlocks_));
    double mass = 0;
    for (int j = 0; j < g.H; ++j) {  // the sums in buildViewTables' order
      blockSums(*lf_, m, n, j, rowBlocks_, positivePart, sums.data());
      double row = 0;
      for (double x : sums) row += x;
      mass += row;
    }
    viewMass_[v] = mass;
  });
}

}  // namespace luxfield
