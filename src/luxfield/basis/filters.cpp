#include "luxfield/basis/filters.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "luxfield/image/io.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/parallel.h"

namespace luxfield {
namespace {

constexpr double kMetresPerInch = 0.0254;

// max_kl |sum_ij f_ij B_k[i] B_l[j] - delta_kl| where B_k[i] = integral of phi(x - k) over
// pixel i (grid units): the biorthogonality of a pixel-constant filter f against the primal.
double pixelBiorthogonality(const Image& f, const PiecewisePolynomial& phi,
                            const std::vector<double>& edges) {
  const int n = f.width();
  const auto [p0, p1] = phi.support();
  const double lo = edges.front(), hi = edges.back();
  const long kMin = static_cast<long>(std::floor(lo - p1)),
             kMax = static_cast<long>(std::ceil(hi - p0));
  std::vector<std::vector<double>> B;
  for (long k = kMin; k <= kMax; ++k) {
    std::vector<double> w(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      w[static_cast<size_t>(i)] =
          phi.integral(edges[static_cast<size_t>(i)] - static_cast<double>(k),
                       edges[static_cast<size_t>(i) + 1] - static_cast<double>(k));
    B.push_back(std::move(w));
  }
  double worst = 0;
  for (size_t ku = 0; ku < B.size(); ++ku) {
    // Row r holds v index n-1-r (row 0 is the top of the image, v points up).
    std::vector<double> rowSums(static_cast<size_t>(n), 0.0);
    for (int r = 0; r < n; ++r) {
      double s = 0;
      for (int c = 0; c < n; ++c) s += f.at(c, r) * B[ku][static_cast<size_t>(c)];
      rowSums[static_cast<size_t>(n - 1 - r)] = s;
    }
    for (size_t kv = 0; kv < B.size(); ++kv) {
      double s = 0;
      for (int j = 0; j < n; ++j)
        s += rowSums[static_cast<size_t>(j)] * B[kv][static_cast<size_t>(j)];
      const double expected =
          (static_cast<long>(ku) + kMin == 0 && static_cast<long>(kv) + kMin == 0) ? 1 : 0;
      worst = std::max(worst, std::abs(s - expected));
    }
  }
  return worst;
}

}  // namespace

FilterSlides makeFilterSlides(const BasisPair& basis, const FilterOptions& o) {
  if (!(o.dualWidth > 0) || !std::isfinite(o.dualWidth) || o.dualWidth > 1)
    failParameter("dual width", "must be a positive length up to 1 m, got {} m", o.dualWidth);
  if (!(o.dpi > 0) || !std::isfinite(o.dpi) || o.dpi > 1e5)
    failParameter("dpi", "must be in (0, 100000], got {}", o.dpi);
  const long side = std::lround(o.dualWidth * o.dpi / kMetresPerInch);
  if (side < 8)
    failParameter("dpi", "{} dpi gives only {} pixels across a {} mm filter; need at least 8",
                  o.dpi, side, o.dualWidth * 1e3);
  if (side > kMaxImageSide)
    failParameter("dpi", "{} dpi gives {} pixels across a {} mm filter; at most {} are supported",
                  o.dpi, side, o.dualWidth * 1e3, kMaxImageSide);
  if (o.filmDensityRange && !(*o.filmDensityRange > 1))
    failParameter("film density range", "must be 1:N with N > 1");
  if (o.filmLevels < 2 || o.filmLevels > 1 << 20)
    failParameter("film levels", "must be in [2, {}], got {}", 1 << 20, o.filmLevels);

  const PiecewisePolynomial& dual = basis.dual.phiDual;
  const auto [lo, hi] = dual.support();
  const int n = static_cast<int>(side);

  FilterSlides s;
  s.side = n;
  s.dualWidth = o.dualWidth;
  s.dpi = o.dpi;
  s.pixelPitch = o.dualWidth / n;
  s.filmDensityRange = o.filmDensityRange;
  s.filmLevels = o.filmLevels;
  s.gridStep = o.dualWidth / (hi - lo);

  // 1. Pixel averages of the separable dual, exact from its antiderivative: the average of
  //    phiDual(x) phiDual(y) over a pixel is the product of the two 1D averages.
  std::vector<double> edges(static_cast<size_t>(n) + 1), avg(static_cast<size_t>(n));
  for (int i = 0; i <= n; ++i) edges[static_cast<size_t>(i)] = lo + (hi - lo) * i / n;
  for (int i = 0; i < n; ++i) {
    const double a = edges[static_cast<size_t>(i)], b = edges[static_cast<size_t>(i) + 1];
    avg[static_cast<size_t>(i)] = dual.integral(a, b) / (b - a);
  }
  s.ideal = Image(n, n, 1);
  double peakPos = 0, peakNeg = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double v = avg[static_cast<size_t>(c)] * avg[static_cast<size_t>(n - 1 - r)];
      s.ideal.at(c, r) = static_cast<float>(v);
      peakPos = std::max(peakPos, v);
      peakNeg = std::max(peakNeg, -v);
    }
  s.scalePositive = peakPos;
  s.scaleNegative = peakNeg;

  // 2. Split and quantize: 16-bit transmittance, or a film recorder's density steps.
  const double minT = o.filmDensityRange ? 1.0 / *o.filmDensityRange : 0.0;
  const double densityStep =
      o.filmDensityRange ? std::log10(*o.filmDensityRange) / (o.filmLevels - 1) : 0.0;
  auto print = [&](double t) {
    if (o.filmDensityRange) {
      t = std::max(t, minT);
      const double d = std::round(-std::log10(t) / densityStep) * densityStep;
      t = std::pow(10.0, -d);
    }
    return std::round(std::clamp(t, 0.0, 1.0) * 65535.0) / 65535.0;
  };
  s.positive = Image(n, n, 1);
  s.negative = Image(n, n, 1);
  parallelFor(0, n, [&](int64_t r64) {
    const int r = static_cast<int>(r64);
    for (int c = 0; c < n; ++c) {
      const double v = s.ideal.at(c, r);
      const double tp = peakPos > 0 ? std::max(v, 0.0) / peakPos : 0.0;
      const double tn = peakNeg > 0 ? std::max(-v, 0.0) / peakNeg : 0.0;
      s.positive.at(c, r) = static_cast<float>(print(tp));
      s.negative.at(c, r) = static_cast<float>(print(tn));
    }
  });

  // 3. What the recombined print is worth: against the ideal pixels, and its biorthogonality.
  Image printed(n, n, 1);
  double sumSq = 0, sumPrinted = 0;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double v = combineMeasurements(s.positive.at(c, r), s.negative.at(c, r),
                                           s.scalePositive, s.scaleNegative);
      printed.at(c, r) = static_cast<float>(v);
      const double e = v - s.ideal.at(c, r);
      s.errors.maxAbs = std::max(s.errors.maxAbs, std::abs(e));
      sumSq += e * e;
      sumPrinted += v;
    }
  const double pixelArea = ((hi - lo) / n) * ((hi - lo) / n);  // in grid units squared
  s.errors.rms = std::sqrt(sumSq / (static_cast<double>(n) * n));
  s.errors.relativeToPeak = s.errors.maxAbs / std::max(peakPos, peakNeg);
  s.errors.integralError = std::abs(sumPrinted * pixelArea - 1.0);
  const PiecewisePolynomial& phi = basis.primal.function();
  s.errors.biorthogonality = pixelBiorthogonality(printed, phi, edges);
  s.pixelBiorthogonality = pixelBiorthogonality(s.ideal, phi, edges);
  return s;
}

namespace {
nlohmann::json errorsJson(const FilterErrors& e) {
  return {{"maxAbs", e.maxAbs},
          {"rms", e.rms},
          {"maxAbsRelativeToPeak", e.relativeToPeak},
          {"integralError", e.integralError},
          {"biorthogonalityError", e.biorthogonality}};
}

}  // namespace

void writeFilterFolder(const fs::path& dir, const BasisPair& pair, const FilterSlides& s) {
  ensureOutputDirectory(dir);
  OutputBatch batch;
  const PngWriteOptions png{.bitDepth = 16, .srgbEncode = false, .dpi = s.dpi};
  writePng(batch.stage(dir / "dual_positive.png"), s.positive, png);
  writePng(batch.stage(dir / "dual_negative.png"), s.negative, png);
  writeExr(batch.stage(dir / "dual_ideal.exr"), s.ideal);

  const DualSpec& spec = pair.dual.spec;
  const auto [d0, d1] = pair.dual.phiDual.support();
  nlohmann::json j = {
      {"format", "luxfield-filters"},
      {"version", 1},
      {"basis", pair.primal.name()},
      {"dual",
       {{"supportGridSteps", {d0, d1}},
        {"degree", spec.degree},
        {"continuity", spec.continuity},
        {"knotsPerGridStep", spec.knotsPerUnit},
        {"criterion", toString(spec.criterion)},
        {"partitionOfUnity", spec.partitionOfUnity},
        {"peak", pair.dual.phiDual.maxValue()},
        {"lowest", pair.dual.phiDual.minValue()}}},
      {"units", "metres"},
      {"dualWidth", s.dualWidth},
      {"gridStep", s.gridStep},
      {"dpi", s.dpi},
      {"pixels", s.side},
      {"pixelPitch", s.pixelPitch},
      {"filter",
       "transmittance(u, v) = phiDual(u / gridStep) * phiDual(v / gridStep), u, v from the "
       "filter centre; each pixel holds the average over its area"},
      {"slides",
       {{"positive", {{"file", "dual_positive.png"}, {"scale", s.scalePositive}}},
        {"negative", {{"file", "dual_negative.png"}, {"scale", s.scaleNegative}}}}},
      {"encoding",
       "16-bit grey PNG, value / 65535 = transmittance (65535 = white = fully transparent, "
       "0 = opaque); pHYs holds the print resolution; row 0 is the top (+v)"},
      {"combine",
       {{"formula", "E = scalePositive * E_positive - scaleNegative * E_negative"},
        {"scalePositive", s.scalePositive},
        {"scaleNegative", s.scaleNegative},
        {"note",
         s.scaleNegative > 0
             ? "measure once through each slide with identical exposure, then combine"
             : "the dual has no negative part: one measurement through the positive slide"}}},
      {"printedError", errorsJson(s.errors)},
      {"pixelationBiorthogonalityError", s.pixelBiorthogonality},
      {"idealImage", "dual_ideal.exr: the signed dual per pixel (dual units), float32"},
  };
  if (s.filmDensityRange)
    j["film"] = {{"densityRange", *s.filmDensityRange},
                 {"maxDensity", std::log10(*s.filmDensityRange)},
                 {"levels", s.filmLevels}};
  else
    j["film"] = nullptr;
  writeTextFileAtomic(batch.stage(dir / "filters.json"), j.dump(2) + "\n");
  batch.commitAll();
}

}  // namespace luxfield
