#include "luxfield/lightfield/nonnegative.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"

namespace luxfield {

namespace {

// The neighbours of coefficient i (view-major index, as LightField::index), -1 where none.
struct Stencil {
  int W, H, Nu, Nv;
  long perView;
  // Window pixels to step along k (l) for the next view along m (n) to keep the direction
  // (position moves) and to come one absolute pixel back towards the same one (diagonal moves;
  // none when a grid step is a single pixel, where that is the same absolute pixel).
  int posS, posT, diagS, diagT;
  bool diagonalS, diagonalT;
  int neighbours(size_t i, std::array<long, kStencilSize>& out) const {
    const long li = static_cast<long>(i);
    const int k = static_cast<int>(li % W), j = static_cast<int>((li / W) % H);
    const long view = li / perView;
    const int m = static_cast<int>(view % Nu), n = static_cast<int>(view / Nu);
    const long row = static_cast<long>(W), next = perView, up = perView * Nu;
    int c = 0;
    auto add = [&](bool ok, long q) {
      if (ok) out[static_cast<size_t>(c++)] = q;
    };
    auto alongM = [&](int dk) {
      add(m > 0 && k - dk >= 0 && k - dk < W, li - next - dk);
      add(m + 1 < Nu && k + dk >= 0 && k + dk < W, li + next + dk);
    };
    auto alongN = [&](int dj) {
      add(n > 0 && j - dj >= 0 && j - dj < H, li - up - dj * row);
      add(n + 1 < Nv && j + dj >= 0 && j + dj < H, li + up + dj * row);
    };
    alongM(posS);
    alongN(posT);
    if (diagonalS) alongM(diagS);
    if (diagonalT) alongN(diagT);
    return c;
  }
};

// The stencil of a geometry: a grid step is q = du / ds pixels of M (rounded), the window moves
// sw per view, so the same direction from the next view is q - sw window pixels on.
Stencil stencilOf(const LightFieldGeometry& g) {
  const int qs = std::max(1, static_cast<int>(std::lround(g.du / g.ds))),
            qt = std::max(1, static_cast<int>(std::lround(g.dv / g.dt)));
  return {g.W,       g.H,       g.Nu,          g.Nv,          static_cast<long>(g.pixelsPerView()),
          qs - g.sw, qt - g.sh, qs - 1 - g.sw, qt - 1 - g.sh, qs > 1,
          qt > 1};
}

}  // namespace

std::vector<float> nonNegativeCoefficients(const LightField& lf, NonNegativeStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const LightFieldGeometry& g = lf.geometry();
  std::vector<float> views = lf.viewData();
  NonNegativeStats s;
  s.coefficients = views.size();
  double peak = 0, mostNegative = 0;
  std::array<double, 3> before{0, 0, 0};
  for (size_t i = 0; i < views.size(); ++i) {
    const double v = views[i];
    peak = std::max(peak, std::abs(v));
    mostNegative = std::min(mostNegative, v);
    s.negativeCoefficients += v < 0;
    before[i % 3] += v;
  }
  s.mostNegative = peak > 0 ? mostNegative / peak : 0;
  auto finish = [&] {
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (stats) *stats = s;
    return views;
  };
  if (s.negativeCoefficients == 0) return finish();

  const Stencil stencil = stencilOf(g);
  const size_t count = g.viewCount() * g.pixelsPerView();
  double moved = 0, total = 0;
  // The three channels are independent problems: one each on a thread.
  std::array<double, 3> movedPerChannel{0, 0, 0}, farthest{0, 0, 0}, leftOver{0, 0, 0};
  parallelFor(0, 3, [&](int64_t channel) {
    const size_t c = static_cast<size_t>(channel);
    std::vector<uint32_t> stamp(count, 0);
    uint32_t serial = 0;
    std::vector<size_t> ring, nextRing;
    std::array<long, kStencilSize> nb{};
    double channelMoved = 0, channelLeft = 0;
    int channelFarthest = 0;
    for (size_t i = 0; i < count; ++i) {
      float& own = views[3 * i + c];
      if (!(own < 0)) continue;
      double deficit = -static_cast<double>(own);
      channelMoved += deficit;
      own = 0;
      if (++serial == 0) {  // wrapped: a fresh stamp array
        std::fill(stamp.begin(), stamp.end(), 0u);
        serial = 1;
      }
      stamp[i] = serial;
      ring.assign(1, i);
      for (int r = 1; r <= kMaxTransportSteps && deficit > 0 && !ring.empty(); ++r) {
        nextRing.clear();
        double available = 0;
        for (size_t q : ring) {
          const int n = stencil.neighbours(q, nb);
          for (int t = 0; t < n; ++t) {
            const size_t p = static_cast<size_t>(nb[static_cast<size_t>(t)]);
            if (stamp[p] == serial) continue;
            stamp[p] = serial;
            nextRing.push_back(p);
            available += std::max(0.0f, views[3 * p + c]);
          }
        }
        std::swap(ring, nextRing);
        if (!(available > 0)) continue;
        // Every coefficient with light in the ring gives the same fraction of it.
        const double share = std::min(1.0, deficit / available);
        for (size_t p : ring) {
          float& v = views[3 * p + c];
          if (v > 0) v = share >= 1 ? 0.0f : static_cast<float>(v - share * v);
        }
        deficit = share >= 1 ? deficit - available : 0;
        channelFarthest = std::max(channelFarthest, r);
      }
      channelLeft += std::max(0.0, deficit);
    }
    movedPerChannel[c] = channelMoved;
    farthest[c] = channelFarthest;
    leftOver[c] = channelLeft;
  });
  // Negative light with no light in reach (a light field darker than 0 over a whole region) is
  // dropped, and the channel scaled back onto its Eq. 10 flux; a channel whose sum is not
  // positive becomes 0.
  std::array<double, 3> after{0, 0, 0};
  for (size_t i = 0; i < views.size(); ++i) after[i % 3] += views[i];
  for (size_t c = 0; c < 3; ++c) {
    if (before[c] > 0) {
      moved += movedPerChannel[c] / before[c];
      total += 1;
    }
    s.unreachedFlux = std::max(s.unreachedFlux, before[c] > 0 ? leftOver[c] / before[c] : 0.0);
    s.farthest = std::max(s.farthest, static_cast<int>(farthest[c]));
  }
  for (size_t i = 0; i < views.size(); ++i) {
    const size_t c = i % 3;
    views[i] = before[c] > 0 && after[c] > 0 ? static_cast<float>(views[i] * (before[c] / after[c]))
                                             : 0.0f;
  }
  s.movedFlux = total > 0 ? moved / total : 0;
  return finish();
}

LightField makeNonNegative(const LightField& lf, NonNegativeStats* stats) {
  if (lf.info().coefficients == Coefficients::NonNegative) {
    if (stats) *stats = NonNegativeStats{};
    return lf;
  }
  NonNegativeStats local;
  std::vector<float> views = nonNegativeCoefficients(lf, &local);
  if (stats) *stats = local;
  // Without a negative coefficient the measurement is its own non-negative field (and says so).
  if (local.negativeCoefficients == 0) return lf;
  LightFieldInfo info = lf.info();
  info.coefficients = Coefficients::NonNegative;
  return LightField(lf.geometry(), info, views, lf.storageKind());
}

LightField fieldFor(LightField measured, FieldReconstruction r, NonNegativeStats* stats) {
  if (r != FieldReconstruction::NonNegative) {
    if (stats) *stats = NonNegativeStats{};
    return measured;
  }
  return makeNonNegative(measured, stats);
}

}  // namespace luxfield
