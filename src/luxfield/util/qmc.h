// Randomized quasi-Monte Carlo: the R4 Kronecker sequence (Roberts 2018, alpha_i = g^-i with g
// the real root of x^5 = x + 1), randomly shifted per replicate (Cranley-Patterson), which keeps
// each replicate's estimate unbiased so independent replicates give an error estimate.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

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
    const double x = shift_[static_cast<size_t>(dim)] +
                     static_cast<double>(i) * kAlpha[static_cast<size_t>(dim)];
    return x - std::floor(x);
  }

 private:
  static constexpr double kG = 1.1673039782614187;
  static constexpr std::array<double, 4> kAlpha = {1 / kG, 1 / (kG * kG), 1 / (kG * kG * kG),
                                                   1 / (kG * kG * kG * kG)};
  std::array<double, 4> shift_{};
};

namespace detail {

// Direction numbers v[b] (bit b of the index), 32-bit fractions. Dimension 0 is van der
// Corput's; dimensions 1-5 from primitive polynomials of degree s with coefficients a and
// initial m_1..m_s (Joe and Kuo's rows d = 2..6).
constexpr std::array<std::array<uint32_t, 32>, 6> sobolDirections() {
  struct Primitive {
    uint32_t s, a;
    std::array<uint32_t, 4> m;
  };
  constexpr std::array<Primitive, 5> p = {{{1, 0, {1, 0, 0, 0}},
                                           {2, 1, {1, 3, 0, 0}},
                                           {3, 1, {1, 3, 1, 0}},
                                           {3, 2, {1, 1, 1, 0}},
                                           {4, 1, {1, 1, 3, 3}}}};
  std::array<std::array<uint32_t, 32>, 6> v{};
  for (size_t b = 0; b < 32; ++b) v[0][b] = 1u << (31 - b);
  for (size_t d = 1; d < 6; ++d) {
    const Primitive& q = p[d - 1];
    for (size_t b = 0; b < q.s; ++b) v[d][b] = q.m[b] << (31 - b);
    for (size_t b = q.s; b < 32; ++b) {
      uint32_t x = v[d][b - q.s] ^ (v[d][b - q.s] >> q.s);
      for (uint32_t k = 1; k < q.s; ++k)
        if ((q.a >> (q.s - 1 - k)) & 1u) x ^= v[d][b - k];
      v[d][b] = x;
    }
  }
  return v;
}

}  // namespace detail

// The Sobol sequence in its first six dimensions (Joe and Kuo's direction numbers,
// new-joe-kuo-6.21201), each dimension Owen-scrambled (nested uniform scrambling by Burley's
// hash, "Practical Hash-based Owen Scrambling", JCGT 2020) with a seed of its own. The points
// stay a (t, m, s)-net in base 2: every aligned block of 2^m consecutive indices has one point in
// each interval of width 2^-m of a dimension, and one in each elementary box of dimensions 0 and
// 1, so parallel blocks of 2^m indices together are the first points; the scrambling makes each
// point uniform on [0, 1)^6 (unbiased estimates) and hides the lattice structure a Kronecker
// sequence shows. Indices below 2^32.
class SobolSequence {
 public:
  static constexpr size_t kDimensions = 6;
  explicit SobolSequence(uint64_t key) {
    uint64_t h = key;
    for (uint32_t& s : seed_) {
      h = mixBits(h);
      s = static_cast<uint32_t>(h >> 32);
    }
  }
  // Coordinate `dim` (0..5) of point i, in [0, 1).
  double operator()(uint32_t i, int dim) const {
    return static_cast<double>(scramble(unscrambled(i, dim), seed_[static_cast<size_t>(dim)])) *
           0x1.0p-32;
  }
  // Coordinate `dim` of the points g(i) = i ^ (i >> 1) (Gray-code order) for i = first, first + 1,
  // ..., first + out.size() - 1: successive Gray codes differ in one bit, so each point is its
  // predecessor and one direction number. An aligned block of 2^m indices visits an aligned block
  // of 2^m points, so it keeps the nets.
  void grayCodeRun(uint32_t first, int dim, std::span<double> out) const {
    const std::array<uint32_t, 32>& v = kDirections[static_cast<size_t>(dim)];
    const uint32_t seed = seed_[static_cast<size_t>(dim)];
    uint32_t x = unscrambled(first ^ (first >> 1), dim);
    for (size_t j = 0; j < out.size(); ++j) {
      if (j > 0) x ^= v[static_cast<size_t>(std::countr_zero(first + static_cast<uint32_t>(j)))];
      out[j] = static_cast<double>(scramble(x, seed)) * 0x1.0p-32;
    }
  }
  // The unscrambled sequence's coordinate as 32 bits of a binary fraction.
  static uint32_t unscrambled(uint32_t i, int dim) {
    const std::array<uint32_t, 32>& v = kDirections[static_cast<size_t>(dim)];
    uint32_t x = 0;
    for (size_t b = 0; i != 0; ++b, i >>= 1)
      if (i & 1u) x ^= v[b];
    return x;
  }
  // Nested uniform scrambling: each bit flipped by a hash of the bits above it.
  static uint32_t scramble(uint32_t x, uint32_t seed) {
    x = reverseBits(x);
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverseBits(x);
  }

 private:
  static constexpr uint32_t reverseBits(uint32_t x) {
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
  }
  static constexpr std::array<std::array<uint32_t, 32>, kDimensions> kDirections =
      detail::sobolDirections();
  std::array<uint32_t, kDimensions> seed_{};
};

}  // namespace luxfield
