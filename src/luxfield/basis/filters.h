// Printable dual filters (docs/METHOD.md section 2): the 2D dual phiDual(u) phiDual(v) has negative
// lobes and values above 1, so it cannot be printed as one transparency. It is split into
//
//   phiDual = scalePositive * T+  -  scaleNegative * T-,      T+, T- in [0, 1],
//
// two slides whose transmittances are opacities a film recorder can print. Each is measured
// separately and the software correction combines the two measurements with the same weights:
//   E = scalePositive * E+  -  scaleNegative * E-.
#pragma once

#include <filesystem>
#include <optional>

#include "luxfield/basis/dual.h"
#include "luxfield/image/image.h"

namespace luxfield {

struct FilterOptions {
  double dualWidth = 0.03;  // metres: the printed square's side (the dual's whole support)
  double dpi = 1016;
  std::optional<double> filmDensityRange;  // e.g. 50000 for 1:50000
  int filmLevels = 4096;                   // density steps of the film recorder
};

// The printed (recombined) filter against the ideal one, per pixel, in dual units.
struct FilterErrors {
  double maxAbs = 0;  // max |printed - ideal|
  double rms = 0;
  double relativeToPeak = 0;   // maxAbs / max |ideal|
  double integralError = 0;    // |integral printed - 1| (the dual integrates to 1)
  double biorthogonality = 0;  // max_kl |integral printed phi_k(u) phi_l(v) - delta_kl|
};

struct FilterSlides {
  int side = 0;           // pixels per side
  double pixelPitch = 0;  // metres
  double gridStep = 0;    // metres between filter centres on S
  double dualWidth = 0, dpi = 0;
  double scalePositive = 0, scaleNegative = 0;
  std::optional<double> filmDensityRange;
  int filmLevels = 0;
  Image ideal;                      // pixel averages of phiDual(u) phiDual(v), dual units, signed
  Image positive, negative;         // transmittances as printed (after 16-bit or film quantization)
  FilterErrors errors;              // printed (recombined) against `ideal`
  double pixelBiorthogonality = 0;  // the same check on `ideal`: the error of pixelation alone
};

// Fails with a clear error on a bad width or dpi, or a slide too large to print.
FilterSlides makeFilterSlides(const BasisPair& basis, const FilterOptions& options);

// Writes dir/dual_positive.png and dir/dual_negative.png (16-bit grey, pHYs = dpi),
// dir/dual_ideal.exr (the signed dual per pixel) and dir/filters.json: all or nothing.
// Creates dir when missing.
void writeFilterFolder(const std::filesystem::path& dir, const BasisPair& basis,
                       const FilterSlides& slides);

// The software correction: the measurement through phiDual from those through the two slides.
inline double combineMeasurements(double ePositive, double eNegative, double scalePositive,
                                  double scaleNegative) {
  return scalePositive * ePositive - scaleNegative * eNegative;
}

}  // namespace luxfield
