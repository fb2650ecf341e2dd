#include "luxfield/acquire/projector_exact.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>

#include <Eigen/Dense>

#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/quadrature.h"

namespace luxfield {

namespace {

// One axis of the measurement: slide cell xi = Au u + As s + B, lens coordinate q = beta u - zeta
// s, the pixel's box |As| ds cells wide.
struct Axis {
  double Au = 0, As = 0, B = 0, box = 0;
};

// The slide's rows with their first and second cumulative sums along the columns (cells of unit
// width in xi), radiance included.
struct SlideRows {
  int W = 0, H = 0;
  std::vector<double> S, C1, C2;  // [row][i][rgb]: S for i < W, C1 and C2 for i <= W
  std::vector<char> empty;

  // Second cumulative sum at xi (0 left of the slide, linear right of it).
  void c2(int r, double xi, double out[3]) const {
    if (xi <= 0) {
      out[0] = out[1] = out[2] = 0;
      return;
    }
    const size_t base = static_cast<size_t>(r) * (W + 1);
    if (xi >= W) {
      for (int c = 0; c < 3; ++c)
        out[c] = C2[(base + W) * 3 + c] + C1[(base + W) * 3 + c] * (xi - W);
      return;
    }
    const int i = static_cast<int>(xi);
    const double f = xi - i;
    const size_t a = (base + i) * 3, s = (static_cast<size_t>(r) * W + i) * 3;
    for (int c = 0; c < 3; ++c) out[c] = C2[a + c] + f * (C1[a + c] + 0.5 * f * S[s + c]);
  }
  void c1(int r, double xi, double out[3]) const {
    if (xi <= 0) {
      out[0] = out[1] = out[2] = 0;
      return;
    }
    const size_t base = static_cast<size_t>(r) * (W + 1);
    const int i = std::min(W, static_cast<int>(xi));
    const double f = i < W ? xi - i : 0;
    for (int c = 0; c < 3; ++c)
      out[c] =
          C1[(base + i) * 3 + c] + (i < W ? f * S[(static_cast<size_t>(r) * W + i) * 3 + c] : 0);
  }
  // Integral of the box-averaged slide row (box `w` cells, centred) from -inf to xi.
  void k(int r, double xi, double w, double out[3]) const {
    if (w < 1e-9) return c1(r, xi, out);
    double a[3], b[3];
    c2(r, xi + 0.5 * w, a);
    c2(r, xi - 0.5 * w, b);
    for (int c = 0; c < 3; ++c) out[c] = (a[c] - b[c]) / w;
  }
};

// The same for the indicator of row r: integral from -inf to xi of the box-averaged indicator.
double rowK(int r, double xi, double w) {
  auto c1 = [](double z) { return std::clamp(z, 0.0, 1.0); };
  if (w < 1e-9) return c1(xi - r);
  auto r2 = [](double z) { return z > 0 ? 0.5 * z * z : 0.0; };
  auto c2 = [&](double z) { return r2(z) - r2(z - 1); };
  return (c2(xi + 0.5 * w - r) - c2(xi - 0.5 * w - r)) / w;
}

#include "luxfield/acquire/projector_exact_kernels.h"  // the inner loops (SIMD)

}  // namespace

namespace {

// Everything the two passes share: the slide's tables, the two axes, the geometry term as an
// exponential sum and the layout of the functions f = (filter term, exponential term) in a row.
struct ExactSetup {
  std::shared_ptr<const ProjectorSlideTables> ownTables;  // when the caller passed none
  const SlideRows* rows = nullptr;
  Axis ax, ay;
  double beta = 0, zeta = 0, R = 0;  // lens q = beta u - zeta s; the aperture radius
  ExpSum es;
  std::vector<double> termWeight;  // d^2 w_i e^{-t_i d^2}
  int K = 0;                       // exponential terms
  int nT = 0, nf = 0;              // filter terms, functions (term t's are t K ... t K + K - 1)
  int nf3 = 0, n8 = 0;             // nf x 3 channels, padded to a multiple of 8 floats
  int Ex = 0, Ey = 0;              // filter intervals per axis
  std::vector<double> midX, midY;  // their middles
};

// The slide's rows (radiance times transmittance) with their cumulative sums.
SlideRows slideRows(const SlideProjector& projector) {
  const Image& slide = projector.slide();
  const double radiance = projector.params().radiance;
  SlideRows rows;
  rows.W = slide.width();
  rows.H = slide.height();
  const size_t W1 = static_cast<size_t>(rows.W) + 1;
  rows.S.assign(static_cast<size_t>(rows.W) * rows.H * 3, 0.0);
  rows.C1.assign(W1 * rows.H * 3, 0.0);
  rows.C2.assign(W1 * rows.H * 3, 0.0);
  rows.empty.assign(static_cast<size_t>(rows.H), 1);
  for (int r = 0; r < rows.H; ++r)
    for (int i = 0; i < rows.W; ++i)
      for (int ch = 0; ch < 3; ++ch) {
        const double v = radiance * slide.at(i, r, ch);
        const size_t s = (static_cast<size_t>(r) * rows.W + i) * 3 + ch;
        const size_t k0 = (static_cast<size_t>(r) * W1 + i) * 3 + ch, k1 = k0 + 3;
        rows.S[s] = v;
        rows.C1[k1] = rows.C1[k0] + v;
        rows.C2[k1] = rows.C2[k0] + rows.C1[k0] + 0.5 * v;
        if (v != 0) rows.empty[static_cast<size_t>(r)] = 0;
      }
  return rows;
}

}  // namespace

struct ProjectorSlideTables {
  SlideRows rows;
};

std::shared_ptr<const ProjectorSlideTables> projectorSlideTables(const SlideProjector& projector) {
  auto t = std::make_shared<ProjectorSlideTables>();
  t->rows = slideRows(projector);
  return t;
}

namespace {

// The geometry term d^2 / z^2, z = d^2 + a^2 + b^2, as an exponential sum over the range of z
// that the views' pixels and the filter reach.
ExpSum geometryTermSum(const LightFieldGeometry& g, const SeparableFilter& filter) {
  const double hwX = std::max(std::abs(filter.edgesX.front()), std::abs(filter.edgesX.back()));
  const double hwY = std::max(std::abs(filter.edgesY.front()), std::abs(filter.edgesY.back()));
  double aMin = 1e300, aMax = 0, bMin = 1e300, bMax = 0;
  for (int m = 0; m < g.Nu; ++m)
    for (int k : {0, g.W - 1}) {
      const double a0 = g.s0() + (g.offsetS(m) + k + 0.5) * g.ds - g.uView(m);
      aMax = std::max(aMax, std::abs(a0) + hwX + g.ds);
    }
  for (int m = 0; m < g.Nu; ++m)
    for (int k = 0; k < g.W; ++k) {
      const double a0 = g.s0() + (g.offsetS(m) + k + 0.5) * g.ds - g.uView(m);
      aMin = std::min(aMin, std::max(0.0, std::abs(a0) - hwX - g.ds));
    }
  for (int n = 0; n < g.Nv; ++n)
    for (int j = 0; j < g.H; ++j) {
      const double b0 = g.t0() + (g.offsetT(n) + j + 0.5) * g.dt - g.vView(n);
      bMax = std::max(bMax, std::abs(b0) + hwY + g.dt);
      bMin = std::min(bMin, std::max(0.0, std::abs(b0) - hwY - g.dt));
    }
  const double d2 = g.d * g.d;
  return inverseSquareExpSum(d2 + aMin * aMin + bMin * bMin, d2 + aMax * aMax + bMax * bMax, 1e-6);
}

ExactSetup exactSetup(const SlideProjector& projector, const LightFieldGeometry& g,
                      const SeparableFilter& filter, const ProjectorSlideTables* tables) {
  const SlideProjectorParams& p = projector.params();
  const double zf = p.focus, a = projector.slideDistance();
  if (!(g.zS >= 0))
    fail("simulate: the exact projector integrator needs S in front of the lens (zS >= 0)");
  ExactSetup s;
  if (!tables) {
    s.ownTables = projectorSlideTables(projector);
    tables = s.ownTables.get();
  }
  s.rows = &tables->rows;
  s.R = 0.5 * p.aperture;
  const double pw = p.slideWidth / s.rows->W, ph = projector.slideHeight() / s.rows->H;

  // The axes (docs/METHOD.md section 1: S at zS, M at zS + d; the lens at z = 0 images the slide
  // plane onto the focus plane z = zf with the slide point p = -(a / zf) p').
  const double c = (zf - g.zS) / g.d;
  s.beta = 1 + g.zS / g.d;
  s.zeta = g.zS / g.d;
  const double alphaX = -(a / zf) / pw, alphaY = (a / zf) / ph;
  s.ax = {alphaX * (1 - c), alphaX * c, 0.5 * p.slideWidth / pw, std::abs(alphaX * c) * g.ds};
  s.ay = {alphaY * (1 - c), alphaY * c, 0.5 * projector.slideHeight() / ph,
          std::abs(alphaY * c) * g.dt};

  s.es = geometryTermSum(g, filter);
  s.K = static_cast<int>(s.es.w.size());
  const double d2 = g.d * g.d;
  s.termWeight.resize(static_cast<size_t>(s.K));
  for (int i = 0; i < s.K; ++i)
    s.termWeight[static_cast<size_t>(i)] =
        d2 * s.es.w[static_cast<size_t>(i)] * std::exp(-s.es.t[static_cast<size_t>(i)] * d2);

  s.nT = static_cast<int>(filter.terms.size());
  s.nf = s.nT * s.K;
  // Per row: nf functions x 3 channels, padded to a multiple of 8 floats (zero weights) for the
  // vector loops.
  s.nf3 = s.nf * 3;
  s.n8 = (s.nf3 + 7) / 8 * 8;
  LUXFIELD_CHECK(s.n8 <= kMaxFunctions3);

  s.Ex = static_cast<int>(filter.edgesX.size()) - 1;
  s.Ey = static_cast<int>(filter.edgesY.size()) - 1;
  s.midX.resize(static_cast<size_t>(s.Ex));
  s.midY.resize(static_cast<size_t>(s.Ey));
  for (int e = 0; e < s.Ex; ++e)
    s.midX[static_cast<size_t>(e)] =
        0.5 * (filter.edgesX[static_cast<size_t>(e)] + filter.edgesX[static_cast<size_t>(e) + 1]);
  for (int e = 0; e < s.Ey; ++e)
    s.midY[static_cast<size_t>(e)] =
        0.5 * (filter.edgesY[static_cast<size_t>(e)] + filter.edgesY[static_cast<size_t>(e) + 1]);
  return s;
}

// Pass 1, per (n, j): the Y weights of every slide row its footprint touches, with the
// exponential weights folded in, and where each row lies on the lens.
// Where the aperture edge cuts a pixel's filter, each row's lens chord is taken at one lens y, so
// the weights are kept in segments too: a row's share of a group of kGroup filter intervals, with
// the lens y at the middle of the part of the filter where the two overlap. Far from focus a slide
// row is a thin strip of the filter (one segment per row); near the focus plane a row covers much
// of it (the ray's slide point barely moves with u), and one chord at the row's centre would be
// wrong by the whole change of the disc's width over it.
struct RowWeights {
  int r0 = 0, count = 0;
  std::vector<float> w;  // [row - r0][f][rgb]: the weight of f, repeated per channel
  // The segments, by segH decreasing.
  std::vector<int> segRow;   // per segment: its slide row
  std::vector<double> segH;  // per segment: half the lens disc's chord at the lens y of its middle
  std::vector<float> segW;   // [segment][f][rgb]
  double qLo = 0, qHi = 0;   // lens y range of the filter
};

// The segments by their chord, longest first: for a column, those whose chord spans the whole
// filter come first (their rows' whole X integrals), those whose chord misses it last.
void sortSegmentsByChord(RowWeights& rw, int n8) {
  const size_t nSeg = rw.segRow.size();
  std::vector<size_t> order(nSeg);
  for (size_t i = 0; i < nSeg; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return rw.segH[a] > rw.segH[b]; });
  std::vector<int> row(nSeg);
  std::vector<double> h(nSeg);
  std::vector<float> w(rw.segW.size());
  for (size_t i = 0; i < nSeg; ++i) {
    row[i] = rw.segRow[order[i]];
    h[i] = rw.segH[order[i]];
    std::copy_n(&rw.segW[order[i] * static_cast<size_t>(n8)], n8, &w[i * static_cast<size_t>(n8)]);
  }
  rw.segRow = std::move(row);
  rw.segH = std::move(h);
  rw.segW = std::move(w);
}

// The filter y range where row r (box included) and the group [ya, yb] overlap: its middle.
double segmentMiddle(const Axis& ay, double xic, int r, double ya, double yb) {
  if (std::abs(ay.Au) > 1e-12) {
    double lo = (r - 0.5 * ay.box - xic) / ay.Au, hi = (r + 1 + 0.5 * ay.box - xic) / ay.Au;
    if (lo > hi) std::swap(lo, hi);
    lo = std::max(lo, ya);
    hi = std::min(hi, yb);
    if (lo <= hi) return 0.5 * (lo + hi);
  }
  return 0.5 * (ya + yb);
}

// The whole rows' weights, as floats for the three channels.
void storeRowWeights(RowWeights& rw, const std::vector<double>& acc, int nf, int n8) {
  for (int rr = 0; rr < rw.count; ++rr)
    for (int f = 0; f < nf; ++f)
      for (int ch = 0; ch < 3; ++ch)
        rw.w[static_cast<size_t>(rr) * n8 + f * 3 + ch] =
            static_cast<float>(acc[static_cast<size_t>(rr) * nf + f]);
}

RowWeights rowWeights(const ExactSetup& s, const LightFieldGeometry& g,
                      const SeparableFilter& filter, int n, int j) {
  constexpr int kGroup = 4;
  const Axis& ay = s.ay;
  const int nf = s.nf, n8 = s.n8;
  const double vn = g.vView(n), tc = g.t0() + (g.offsetT(n) + j + 0.5) * g.dt;
  const double xic = ay.Au * vn + ay.As * tc + ay.B, b0 = tc - vn, q0 = s.beta * vn - s.zeta * tc;
  RowWeights rw;
  const double x0 = xic + ay.Au * filter.edgesY.front(), x1 = xic + ay.Au * filter.edgesY.back();
  const int r0 = std::max(0, static_cast<int>(std::floor(std::min(x0, x1) - 0.5 * ay.box)));
  const int r1 =
      std::min(s.rows->H - 1, static_cast<int>(std::floor(std::max(x0, x1) + 0.5 * ay.box)));
  rw.qLo = q0 + s.beta * filter.edgesY.front();
  rw.qHi = q0 + s.beta * filter.edgesY.back();
  if (r1 < r0) return rw;
  rw.r0 = r0;
  rw.count = r1 - r0 + 1;
  rw.w.assign(static_cast<size_t>(rw.count) * n8, 0.0f);
  std::vector<double> acc(static_cast<size_t>(rw.count) * nf, 0.0), coef(static_cast<size_t>(nf));
  std::vector<double> gacc(static_cast<size_t>(rw.count) * nf, 0.0);  // the current group's
  int gLo = rw.count, gHi = -1;  // rows (- r0) the current group touched
  auto flushGroup = [&](int e0, int e1) {
    const double ya = filter.edgesY[static_cast<size_t>(e0)],
                 yb = filter.edgesY[static_cast<size_t>(e1)];
    for (int rr = gLo; rr <= gHi; ++rr) {
      double* ga = &gacc[static_cast<size_t>(rr) * nf];
      bool any = false;
      for (int f = 0; f < nf; ++f) any = any || ga[f] != 0;
      if (!any) continue;
      // A segment whose lens y misses the disc has no chord: it is left out (its weight is in
      // the whole row's, for pixels inside the disc).
      const double qy = q0 + s.beta * segmentMiddle(ay, xic, r0 + rr, ya, yb),
                   h2 = s.R * s.R - qy * qy;
      if (h2 <= 0) {
        for (int f = 0; f < nf; ++f) {
          acc[static_cast<size_t>(rr) * nf + f] += ga[f];
          ga[f] = 0;
        }
        continue;
      }
      rw.segRow.push_back(r0 + rr);
      rw.segH.push_back(std::sqrt(h2));
      const size_t at = rw.segW.size();
      rw.segW.resize(at + static_cast<size_t>(n8), 0.0f);
      for (int f = 0; f < nf; ++f) {
        for (int ch = 0; ch < 3; ++ch)
          rw.segW[at + static_cast<size_t>(f) * 3 + ch] = static_cast<float>(ga[f]);
        acc[static_cast<size_t>(rr) * nf + f] += ga[f];
        ga[f] = 0;
      }
    }
    gLo = rw.count;
    gHi = -1;
  };
  for (int e = 0; e < s.Ey; ++e) {
    if (e > 0 && e % kGroup == 0) flushGroup(e - kGroup, e);
    const double y0 = filter.edgesY[static_cast<size_t>(e)],
                 y1 = filter.edgesY[static_cast<size_t>(e) + 1];
    const double xa = xic + ay.Au * y0, xb = xic + ay.Au * y1, ym = s.midY[static_cast<size_t>(e)];
    bool any = false;
    for (int t = 0; t < s.nT; ++t)
      for (int i = 0; i < s.K; ++i) {
        const double v = filter.terms[static_cast<size_t>(t)].y[static_cast<size_t>(e)] *
                         s.termWeight[static_cast<size_t>(i)] *
                         std::exp(-s.es.t[static_cast<size_t>(i)] * (b0 - ym) * (b0 - ym));
        coef[static_cast<size_t>(t * s.K + i)] = v;
        any = any || v != 0;
      }
    if (!any) continue;
    const int ra = std::max(r0, static_cast<int>(std::floor(std::min(xa, xb) - 0.5 * ay.box)));
    const int rb = std::min(r1, static_cast<int>(std::floor(std::max(xa, xb) + 0.5 * ay.box)));
    for (int r = ra; r <= rb; ++r) {
      double integral;
      if (std::abs(xb - xa) > 1e-7)
        integral = (rowK(r, xb, ay.box) - rowK(r, xa, ay.box)) / ay.Au;
      else {  // the filter interval does not move across the slide: the box average at its centre
        const double xm = 0.5 * (xa + xb), h = 1e-4;
        integral = (rowK(r, xm + h, ay.box) - rowK(r, xm - h, ay.box)) / (2 * h) * (y1 - y0);
      }
      if (integral == 0) continue;
      double* out = &gacc[static_cast<size_t>(r - r0) * nf];
      for (int f = 0; f < nf; ++f) out[f] += coef[static_cast<size_t>(f)] * integral;
      gLo = std::min(gLo, r - r0);
      gHi = std::max(gHi, r - r0);
    }
  }
  flushGroup((s.Ey - 1) / kGroup * kGroup, s.Ey);
  sortSegmentsByChord(rw, n8);
  storeRowWeights(rw, acc, nf, n8);
  return rw;
}

// Pass 2, per (m, k) ("column"): every slide row's X integral along the filter, and its
// cumulative table for the rows a clipped pixel needs. The buffers are allocated once per worker
// (allocate) and refilled for every column it takes (integrate).
struct Column {
  int m = 0, k = 0;
  // Lens x of the filter's centre, and the distances from the lens axis to the filter's nearest
  // and farthest x: a chord of half-width h (on the lens) spans the whole filter where
  // h >= qxFar and misses it where h <= qxNear.
  double q0 = 0, qxNear = 0, qxFar = 0;
  std::vector<float> rx;           // [row][n8]: whole X integrals
  std::vector<double> coef, vals;  // [interval][n8], [row][interval][rgb]
  std::vector<double> xi;          // per filter edge: its slide cell
  std::vector<char> state;         // per row: 0 nothing, 1 sum only, 2 cumulative table built
  std::unique_ptr<float[]> cd;     // [row][edge][n8], built row by row on demand

  void allocate(const ExactSetup& s) {
    rx.assign(static_cast<size_t>(s.rows->H) * s.n8, 0.0f);
    coef.assign(static_cast<size_t>(s.Ex) * s.n8, 0.0);
    vals.resize(static_cast<size_t>(s.rows->H) * s.Ex * 3);
    xi.resize(static_cast<size_t>(s.Ex) + 1);
    state.assign(static_cast<size_t>(s.rows->H), 0);
    cd.reset(new float[static_cast<size_t>(s.rows->H) * rowStride(s)]);
  }
  static size_t rowStride(const ExactSetup& s) { return static_cast<size_t>(s.Ex + 1) * s.n8; }

  void integrate(const ExactSetup& s, const LightFieldGeometry& g, const SeparableFilter& filter,
                 int mk);
  // Row r's cumulative table ([edge][n8]: the X integral from the filter's left edge to each
  // edge), built the first time a row is asked for.
  const float* table(const ExactSetup& s, int r);
};

// noinline (and pixelIrradiance): their shares stay apart in a profile; no slower, measured.
__attribute__((noinline)) void Column::integrate(const ExactSetup& s, const LightFieldGeometry& g,
                                                 const SeparableFilter& filter, int mk) {
  const Axis& ax = s.ax;
  const std::vector<double>& ex = filter.edgesX;
  const int Ex = s.Ex, n8 = s.n8;
  m = mk / g.W;
  k = mk % g.W;
  const double um = g.uView(m), sc = g.s0() + (g.offsetS(m) + k + 0.5) * g.ds;
  const double xic = ax.Au * um + ax.As * sc + ax.B, a0 = sc - um;
  q0 = s.beta * um - s.zeta * sc;
  const double qxLo = q0 + s.beta * ex.front(), qxHi = q0 + s.beta * ex.back();
  qxFar = std::max(std::abs(qxLo), std::abs(qxHi));
  qxNear = qxLo > 0 ? qxLo : qxHi < 0 ? -qxHi : 0.0;
  for (int e = 0; e < Ex; ++e) {
    const double xm = s.midX[static_cast<size_t>(e)];
    for (int t = 0; t < s.nT; ++t)
      for (int i = 0; i < s.K; ++i)
        for (int ch = 0; ch < 3; ++ch)
          coef[static_cast<size_t>(e) * n8 + (t * s.K + i) * 3 + ch] =
              filter.terms[static_cast<size_t>(t)].x[static_cast<size_t>(e)] *
              std::exp(-s.es.t[static_cast<size_t>(i)] * (a0 - xm) * (a0 - xm));
  }
  double* xs = xi.data();
  for (int e = 0; e <= Ex; ++e) xs[e] = xic + ax.Au * ex[static_cast<size_t>(e)];
  double kPrev[3], kNext[3];
  for (int r = 0; r < s.rows->H; ++r) {
    float* sum = &rx[static_cast<size_t>(r) * n8];
    if (s.rows->empty[static_cast<size_t>(r)] || std::max(xs[0], xs[Ex]) + ax.box < 0 ||
        std::min(xs[0], xs[Ex]) - ax.box > s.rows->W) {
      std::fill(sum, sum + n8, 0.0f);
      state[static_cast<size_t>(r)] = 0;
      continue;
    }
    s.rows->k(r, xs[0], ax.box, kPrev);
    for (int e = 0; e < Ex; ++e) {
      double* v = &vals[(static_cast<size_t>(r) * Ex + e) * 3];
      const double xa = xs[e], xb = xs[e + 1];
      s.rows->k(r, xb, ax.box, kNext);
      if (std::abs(xb - xa) > 1e-7) {
        for (int ch = 0; ch < 3; ++ch) v[ch] = (kNext[ch] - kPrev[ch]) / ax.Au;
      } else {  // the interval does not move across the slide: the box average at its centre
        double hi[3], lo[3];
        const double xm = 0.5 * (xa + xb), h = 1e-4,
                     len = ex[static_cast<size_t>(e) + 1] - ex[static_cast<size_t>(e)];
        s.rows->k(r, xm + h, ax.box, hi);
        s.rows->k(r, xm - h, ax.box, lo);
        for (int ch = 0; ch < 3; ++ch) v[ch] = (hi[ch] - lo[ch]) / (2 * h) * len;
      }
      std::copy(kNext, kNext + 3, kPrev);
    }
    sumRow(sum, coef.data(), vals.data() + static_cast<size_t>(r) * Ex * 3, Ex, s.nf3, n8);
    state[static_cast<size_t>(r)] = 1;
  }
}

const float* Column::table(const ExactSetup& s, int r) {
  float* t = &cd[static_cast<size_t>(r) * rowStride(s)];
  if (state[static_cast<size_t>(r)] == 1) {
    cumulativeRow(t, coef.data(), vals.data() + static_cast<size_t>(r) * s.Ex * 3, s.Ex, s.nf3,
                  s.n8);
    state[static_cast<size_t>(r)] = 2;
  }
  return t;
}

// Where the aperture edge falls for one pixel-view.
enum class ApertureCut { Outside, Inside, Clipped };

// A worker's scratch for pixelIrradiance.
struct PixelScratch {
  std::vector<float> accF;
  std::vector<Chord> chords;  // a clipped pixel-view's
  std::vector<float> zeros;   // n8 zeros: the cumulative value left of the filter
};

// One pixel-view's irradiance through the positive and the negative part: the sum over slide
// rows of Y weight x X integral per (function, channel), over the lens disc's chord at each
// segment where the aperture clips the filter, then the functions summed per slide.
__attribute__((noinline)) ApertureCut pixelIrradiance(const ExactSetup& s,
                                                      const SeparableFilter& filter,
                                                      const RowWeights& rw, Column& col,
                                                      PixelScratch& scratch, double out[2][3]) {
  const std::vector<double>& ex = filter.edgesX;
  const int n8 = s.n8;
  const double R = s.R;
  const double qyFar = std::max(std::abs(rw.qLo), std::abs(rw.qHi));
  const double qyNear = rw.qLo > 0 ? rw.qLo : rw.qHi < 0 ? -rw.qHi : 0.0;
  if (col.qxNear * col.qxNear + qyNear * qyNear >= R * R) return ApertureCut::Outside;
  const bool inside = col.qxFar * col.qxFar + qyFar * qyFar <= R * R;
  std::vector<float>& accF = scratch.accF;
  accF.assign(static_cast<size_t>(n8), 0.0f);
  if (inside) {
    dotRows(accF.data(), rw.w.data(), &col.rx[static_cast<size_t>(rw.r0) * n8], rw.count, n8);
  } else {
    // Each segment's chord of the lens disc, integrated along its row: the cumulative table's
    // rows at the chord's two ends, interpolated, weighted and summed in one pass (sumChords).
    // The ends are found first and their table rows prefetched a few segments ahead: the tables
    // are too large for the caches, and each chord needs four of their rows.
    std::vector<Chord>& chords = scratch.chords;
    chords.clear();
    const int Ex = s.Ex;
    const double x0 = ex.front(), x1 = ex.back(), step = (x1 - x0) / Ex, invStep = 1 / step;
    // Where x, inside the filter, falls: interval e and fraction f. The edges are uniform for
    // every filter made here; the guess is corrected against the edges themselves, so any
    // increasing edges work.
    auto locate = [&](double x, int& e, float& f) {
      e = std::clamp(static_cast<int>((x - x0) * invStep), 0, Ex - 1);
      while (e > 0 && x < ex[static_cast<size_t>(e)]) --e;
      while (e < Ex - 1 && x >= ex[static_cast<size_t>(e) + 1]) ++e;
      f = static_cast<float>((x - ex[static_cast<size_t>(e)]) /
                             (ex[static_cast<size_t>(e) + 1] - ex[static_cast<size_t>(e)]));
    };
    // Almost every chord has an end beyond the filter's (in the paper's configuration a third
    // have both, two thirds one): the cumulative value there is 0 on the left and the row's
    // whole integral on the right, both at hand, so only the ends inside the filter read the
    // table.
    if (scratch.zeros.size() != static_cast<size_t>(n8))
      scratch.zeros.assign(static_cast<size_t>(n8), 0.0f);
    const float* zeros = scratch.zeros.data();
    const double invBeta = 1 / s.beta;
    // The segments come longest chord first: those spanning the whole filter (a third of all
    // in the paper's configuration) are their rows' whole X integrals, summed apart; those
    // missing it are at the end.
    const int whole =
        static_cast<int>(std::partition_point(rw.segH.begin(), rw.segH.end(),
                                              [&](double h) { return h >= col.qxFar; }) -
                         rw.segH.begin());
    const int end =
        static_cast<int>(std::partition_point(rw.segH.begin() + whole, rw.segH.end(),
                                              [&](double h) { return h > col.qxNear; }) -
                         rw.segH.begin());
    sumWholeRows(accF.data(), rw.segW.data(), rw.segRow.data(), col.rx.data(), whole, n8);
    for (int sg = whole; sg < end; ++sg) {
      const int r = rw.segRow[static_cast<size_t>(sg)];
      const double h = rw.segH[static_cast<size_t>(sg)], xl = (-h - col.q0) * invBeta,
                   xr = (h - col.q0) * invBeta;
      if (col.state[static_cast<size_t>(r)] == 0 || xr <= x0 || xl >= x1) continue;
      Chord c;
      c.w = &rw.segW[static_cast<size_t>(sg) * n8];
      c.tableR = xr < x1;
      c.tableL = xl > x0;
      const float* t = c.tableR || c.tableL ? col.table(s, r) : nullptr;
      int e = 0;
      if (c.tableR) {
        locate(xr, e, c.fR);
        c.loR = t + static_cast<size_t>(e) * n8;
        c.hiR = c.loR + n8;
      } else {
        c.loR = c.hiR = &col.rx[static_cast<size_t>(r) * n8];
      }
      if (c.tableL) {
        locate(xl, e, c.fL);
        c.loL = t + static_cast<size_t>(e) * n8;
        c.hiL = c.loL + n8;
      } else {
        c.loL = c.hiL = zeros;
      }
      chords.push_back(c);
    }
    sumChords(accF.data(), chords.data(), chords.size(), n8);
  }
  for (int p = 0; p < 2; ++p)
    for (int ch = 0; ch < 3; ++ch) out[p][ch] = 0;
  for (int t = 0; t < s.nT; ++t) {
    const SeparableFilter::Term& term = filter.terms[static_cast<size_t>(t)];
    for (int ch = 0; ch < 3; ++ch) {
      double sum = 0;
      for (int i = 0; i < s.K; ++i) sum += accF[static_cast<size_t>(t * s.K + i) * 3 + ch];
      out[0][ch] += term.toPositive * sum;
      out[1][ch] += term.toNegative * sum;
    }
  }
  // A slide passes no negative light: where the sum and the difference cancel (no light through
  // one slide), rounding leaves a few 1e-7 of the other either side of 0.
  for (int p = 0; p < 2; ++p)
    for (int ch = 0; ch < 3; ++ch) out[p][ch] = std::max(out[p][ch], 0.0);
  return inside ? ApertureCut::Inside : ApertureCut::Clipped;
}

void measureCore(const SlideProjector& projector, const LightFieldGeometry& g,
                 const SeparableFilter& filter, std::vector<float>& pos, std::vector<float>& neg,
                 ExactStats* stats, bool showProgress, const ProjectorSlideTables* tables) {
  const ExactSetup s = exactSetup(projector, g, filter, tables);

  const int NJ = g.Nv * g.H;
  std::vector<RowWeights> yw(static_cast<size_t>(NJ));
  parallelFor(0, NJ, [&](int64_t idx) {
    yw[static_cast<size_t>(idx)] =
        rowWeights(s, g, filter, static_cast<int>(idx / g.H), static_cast<int>(idx % g.H));
  });

  // Columns go in blocks of kBlock so that each (n, j)'s Y weights are read once per block, not
  // once per column.
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H);
  pos.assign(g.viewCount() * W * H * 3, 0.0f);
  neg.assign(pos.size(), 0.0f);
  const int MK = g.Nu * g.W;
  constexpr int kBlock = 8;
  const int blocks = (MK + kBlock - 1) / kBlock;
  std::atomic<int64_t> nInside{0}, nClipped{0}, nOutside{0};
  std::optional<Progress> progress;
  if (showProgress) progress.emplace("simulate (exact projector integral)", MK);
  // Column buffers are large (the cumulative tables alone are rows x filter intervals x n8 floats
  // per column) and every entry that is read is written first for its column, so they are
  // allocated once per worker and reused by every range it takes: allocating them per range
  // spent most of the time zero-filling fresh pages.
  std::mutex poolMutex;
  std::vector<std::unique_ptr<std::vector<Column>>> pool;
  parallelForRange(0, blocks, 1, [&](int64_t begin, int64_t end) {
    std::unique_ptr<std::vector<Column>> owned;
    {
      std::lock_guard lock(poolMutex);
      if (!pool.empty()) {
        owned = std::move(pool.back());
        pool.pop_back();
      }
    }
    if (!owned) {
      owned = std::make_unique<std::vector<Column>>(static_cast<size_t>(std::min(kBlock, MK)));
      for (Column& column : *owned) column.allocate(s);
    }
    std::vector<Column>& cols = *owned;
    PixelScratch scratch;
    int64_t count[3] = {0, 0, 0};  // by ApertureCut
    for (int64_t blk = begin; blk < end; ++blk) {
      const int c0 = static_cast<int>(blk) * kBlock, nc = std::min(kBlock, MK - c0);
      for (int ci = 0; ci < nc; ++ci)
        cols[static_cast<size_t>(ci)].integrate(s, g, filter, c0 + ci);
      for (int n = 0; n < g.Nv; ++n)
        for (int j = 0; j < g.H; ++j) {
          const RowWeights& rw = yw[static_cast<size_t>(n) * g.H + static_cast<size_t>(j)];
          if (rw.count == 0) continue;
          for (int ci = 0; ci < nc; ++ci) {
            Column& col = cols[static_cast<size_t>(ci)];
            double e[2][3];
            const ApertureCut cut = pixelIrradiance(s, filter, rw, col, scratch, e);
            ++count[static_cast<int>(cut)];
            if (cut == ApertureCut::Outside) continue;
            const size_t v = static_cast<size_t>(n) * g.Nu + static_cast<size_t>(col.m);
            const size_t o =
                ((v * H + static_cast<size_t>(j)) * W + static_cast<size_t>(col.k)) * 3;
            for (int ch = 0; ch < 3; ++ch) {
              pos[o + static_cast<size_t>(ch)] = static_cast<float>(e[0][ch]);
              neg[o + static_cast<size_t>(ch)] = static_cast<float>(e[1][ch]);
            }
          }
        }
      if (progress) progress->advance(nc);
    }
    nOutside += count[static_cast<int>(ApertureCut::Outside)];
    nInside += count[static_cast<int>(ApertureCut::Inside)];
    nClipped += count[static_cast<int>(ApertureCut::Clipped)];
    std::lock_guard lock(poolMutex);
    pool.push_back(std::move(owned));
  });
  if (progress) progress->done();
  if (stats) {
    stats->geometryTerms = s.K;
    stats->geometryError = s.es.maxRelativeError;
    stats->filterTerms = s.nT;
    stats->filterResidual = filter.residual;
    stats->inside = nInside;
    stats->clipped = nClipped;
    stats->outside = nOutside;
  }
}

}  // namespace

void measureSlideProjectorExact(const SlideProjector& projector, const LightFieldGeometry& g,
                                const SeparableFilter& filter, std::vector<float>& pos,
                                std::vector<float>& neg, ExactStats* stats, bool showProgress,
                                int split, const ProjectorSlideTables* tables) {
  if (split < 1 || split > 64) fail("simulate: pixel split {} out of range [1, 64]", split);
  if (split == 1) return measureCore(projector, g, filter, pos, neg, stats, showProgress, tables);
  // Every pixel as split x split smaller ones (the same windows and shifts), averaged.
  LightFieldGeometry fine = g;
  fine.W *= split;
  fine.H *= split;
  fine.ds /= split;
  fine.dt /= split;
  fine.sw *= split;
  fine.sh *= split;
  std::vector<float> fp, fn;
  measureCore(projector, fine, filter, fp, fn, stats, showProgress, tables);
  const size_t W = static_cast<size_t>(g.W), H = static_cast<size_t>(g.H), FW = W * split,
               FH = H * split;
  pos.assign(g.viewCount() * W * H * 3, 0.0f);
  neg.assign(pos.size(), 0.0f);
  const float scale = 1.0f / static_cast<float>(split * split);
  parallelFor(0, static_cast<int64_t>(g.viewCount()), [&](int64_t v) {
    for (size_t fj = 0; fj < FH; ++fj)
      for (size_t fk = 0; fk < FW; ++fk)
        for (size_t c = 0; c < 3; ++c) {
          const size_t src = ((static_cast<size_t>(v) * FH + fj) * FW + fk) * 3 + c;
          const size_t dst = ((static_cast<size_t>(v) * H + fj / split) * W + fk / split) * 3 + c;
          pos[dst] += scale * fp[src];
          neg[dst] += scale * fn[src];
        }
  });
}

}  // namespace luxfield
