// Randomized quasi-Monte Carlo: the R4 Kronecker sequence (Roberts 2018, alpha_i = g^-i with g
// the real root of x^5 = x + 1), randomly shifted per replicate (Cranley-Patterson), which keeps
// each replicate's estimate unbiased so independent replicates give an error estimate.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "luxfield/util/hash.h"

namespace luxfield {

class R4Sequence {
 public:
  // The shift for replicate `key` (e.g. hash of seed, pixel and replicate index).
  explicit R4Sequence(uint64_t key) {
    uint64_t h = key;
    for (double& s : shift_) {
      h = mixBits(h);
      s = static_cast<double>(h >> 11) * 0x1.0p-53;
    }
  }
  // Coordinate `dim` (0..3) of point i, in [0, 1).
  double operator()(int64_t i, int dim) const {
    const double x = shift_[static_cast<size_t>(dim)] + static_cast<double>(i) * kAlpha[static_cast<size_t>(dim)];
    return x - std::floor(x);
  }

 private:
  static constexpr double kG = 1.1673039782614187;
  static constexpr std::array<double, 4> kAlpha = {1 / kG, 1 / (kG * kG), 1 / (kG * kG * kG), 1 / (kG * kG * kG * kG)};
  std::array<double, 4> shift_{};
};

}  // namespace luxfield
