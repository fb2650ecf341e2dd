// Discrete distributions with three lookups of one sample (the comparison):
//   binary search in the cumulative table (O(log n)),
//   a pre-inverted table (the paper's "pre-inverted CDF"; a guide table in the sense of Chen
//   and Asau 1974: entry k holds the first index whose cumulative probability exceeds k / n, so a
//   lookup starts there and steps forwards a constant number of times on average), and
//   Walker's alias method in Vose's numerically stable construction (exactly O(1)).
//
// All three consume one uniform number u in [0, 1) and also return the remainder: a fresh
// uniform number in [0, 1), independent of the chosen index, so one u can also place the sample
// inside the chosen bin (the 4 numbers of a photon in the cell table). The cumulative table is
// kept in every mode: it defines the probabilities (pmf = differences of the stored cumulative
// values, exactly the frequencies the binary and guided lookups produce), so pdfs are
// consistent with sampling to the last bit. Binary search and the guide table return the same
// index for the same u, and are inverted exactly by invert(); the alias method maps u
// differently (same distribution, no monotone inverse).
//
// The functions work on spans so that millions of small distributions can live in a few flat
// arrays (sampling/celltable.h); Distribution1D owns one.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace luxfield {

enum class Lookup { Binary, Inverted, Alias };
std::string toString(Lookup l);
Lookup parseLookup(const std::string& s);  // "binary", "inverted", "alias"

struct DiscreteSample {
  uint32_t index = 0;
  double remainder = 0;  // uniform in [0, 1), independent of index
};

// cdf[i] = P(X <= i), cdf.back() == 1 exactly. Weights must be finite and >= 0; all zero gives
// the uniform distribution. Returns the sum of the weights.
double buildCumulative(std::span<const double> weights, std::span<double> cdf);
inline double pmfFromCumulative(std::span<const double> cdf, uint32_t i) {
  return i == 0 ? cdf[0] : cdf[i] - cdf[i - 1];
}

DiscreteSample sampleBinary(std::span<const double> cdf, double u);

// guide.size() == cdf.size().
void buildGuide(std::span<const double> cdf, std::span<uint32_t> guide);
DiscreteSample sampleGuided(std::span<const double> cdf, std::span<const uint32_t> guide, double u);

// A remainder kept in [0, 1) against rounding.
inline double clampRemainder(double r) { return std::clamp(r, 0.0, 1.0 - 0x1.0p-53); }

// One entry of an alias table: the probability of keeping the bin (float: 24 bits, so the
// selection frequencies match the pmf to ~1e-7) and the bin it gives otherwise, side by side so
// that a lookup reads one 8-byte entry, one cache line.
struct AliasEntry {
  float probability;
  uint32_t alias;
};
static_assert(sizeof(AliasEntry) == 8);

// Vose's construction from the probabilities the cumulative table defines.
void buildAlias(std::span<const double> cdf, std::span<AliasEntry> table);
// The same from the weights themselves, without a cumulative table (finite and >= 0; all zero
// gives the uniform distribution). Returns the sum of the weights.
double buildAliasFromWeights(std::span<const double> weights, std::span<AliasEntry> table);
inline DiscreteSample sampleAlias(std::span<const AliasEntry> table, double u) {
  // Through signed integers: x86-64 converts between double and int64 in one instruction, but
  // not between double and uint64 (tables here are far below 2^63 entries).
  const auto n = static_cast<int64_t>(table.size());
  const double x = u * static_cast<double>(n);
  const int64_t i = std::min(n - 1, static_cast<int64_t>(x));
  const AliasEntry e = table[static_cast<size_t>(i)];
  const double f = x - static_cast<double>(i), q = e.probability;
  // Selected without a branch (f < q is a coin toss).
  const bool own = f < q;
  const double r = own ? f / q : (f - q) / (1 - q);
  return {own ? static_cast<uint32_t>(i) : e.alias, clampRemainder(r)};
}

// The u that binary search or the guide table maps to (index, remainder).
double invertCumulative(std::span<const double> cdf, uint32_t index, double remainder);

class Distribution1D {
 public:
  Distribution1D() = default;
  explicit Distribution1D(std::span<const double> weights, Lookup lookup = Lookup::Alias);

  size_t size() const { return cdf_.size(); }
  double total() const { return total_; }  // sum of the weights it was built from
  double pmf(uint32_t i) const { return pmfFromCumulative(cdf_, i); }
  DiscreteSample sample(double u) const;
  double invert(uint32_t index, double remainder) const {
    return invertCumulative(cdf_, index, remainder);
  }
  Lookup lookup() const { return lookup_; }

 private:
  Lookup lookup_ = Lookup::Alias;
  std::vector<double> cdf_;
  std::vector<AliasEntry> alias_;
  std::vector<uint32_t> guide_;
  double total_ = 0;
};

}  // namespace luxfield
