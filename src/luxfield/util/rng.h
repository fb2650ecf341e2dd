// PCG32 (O'Neill 2014, "PCG: A family of simple fast space-efficient statistically good
// algorithms for random number generation"): 64-bit LCG state, XSH-RR output permutation.
// Every random process in luxfield takes an explicit seed; parallel work derives one stream
// per task (seed, taskIndex) so results do not depend on the thread schedule.
#pragma once

#include <algorithm>
#include <cmath>

#include <cstdint>

namespace luxfield {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0x853c49e6748fea9bULL, uint64_t stream = 0xda3e39cb94b95bdbULL) {
    setSeed(seed, stream);
  }

  void setSeed(uint64_t seed, uint64_t stream = 0xda3e39cb94b95bdbULL) {
    state_ = 0;
    inc_ = (stream << 1u) | 1u;
    nextU32();
    state_ += seed;
    nextU32();
  }

  uint32_t nextU32() {
    const uint64_t old = state_;
    state_ = old * kMultiplier + inc_;
    const auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }

  // Uniform in [0, n) without modulo bias.
  uint32_t uniformInt(uint32_t n) {
    const uint32_t threshold = (~n + 1u) % n;
    for (;;) {
      const uint32_t r = nextU32();
      if (r >= threshold) return r % n;
    }
  }

  // Uniform in [0, 1): 53 random bits.
  double uniform() {
    const uint64_t hi = nextU32() >> 5, lo = nextU32() >> 6;  // 27 + 26 bits
    return static_cast<double>((hi << 26) | lo) * 0x1.0p-53;
  }

  float uniformFloat() { return static_cast<float>(nextU32() >> 8) * 0x1.0p-24f; }

  // Standard normal (Box-Muller, one of the pair; two uniforms per call).
  double normal() {
    const double a = std::max(uniform(), 1e-300), b = uniform();
    return std::sqrt(-2 * std::log(a)) * std::cos(2 * 3.14159265358979323846 * b);
  }

  // Jump ahead by delta steps in O(log delta) (Brown 1994, "Random number generation with
  // arbitrary strides").
  void advance(int64_t delta) {
    uint64_t curMult = kMultiplier, curPlus = inc_, accMult = 1, accPlus = 0;
    auto d = static_cast<uint64_t>(delta);
    while (d > 0) {
      if (d & 1) {
        accMult *= curMult;
        accPlus = accPlus * curMult + curPlus;
      }
      curPlus = (curMult + 1) * curPlus;
      curMult *= curMult;
      d /= 2;
    }
    state_ = accMult * state_ + accPlus;
  }

 private:
  static constexpr uint64_t kMultiplier = 0x5851f42d4c957f2dULL;
  uint64_t state_ = 0, inc_ = 1;
};

}  // namespace luxfield
