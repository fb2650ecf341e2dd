#include "luxfield/sampling/distribution.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {

constexpr EnumNames<Lookup, 3> kLookupNames{
    "lookup",
    {{{Lookup::Binary, "binary"}, {Lookup::Inverted, "inverted"}, {Lookup::Alias, "alias"}}}};
std::string toString(Lookup l) { return kLookupNames.name(l); }
Lookup parseLookup(const std::string& s) { return kLookupNames.parse(s); }

double buildCumulative(std::span<const double> weights, std::span<double> cdf) {
  LUXFIELD_CHECK(weights.size() == cdf.size() && !cdf.empty());
  double total = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i]))
      fail("distribution: weight {} is {}", i, weights[i]);
    total += weights[i];
    cdf[i] = total;
  }
  const size_t n = cdf.size();
  if (total > 0) {
    for (double& c : cdf) c /= total;
  } else {
    for (size_t i = 0; i < n; ++i) cdf[i] = static_cast<double>(i + 1) / static_cast<double>(n);
  }
  cdf[n - 1] = 1;
  return total;
}

DiscreteSample sampleBinary(std::span<const double> cdf, double u) {
  // std::upper_bound over cdf[0, n - 1) without a branch on the comparisons (each is a coin
  // toss, so a branch mispredicts about half of them): the same index.
  const double* first = cdf.data();
  size_t len = cdf.size() - 1;
  while (len > 0) {
    const size_t half = len / 2;
    const bool right = first[half] <= u;
    first = right ? first + half + 1 : first;
    len = right ? len - half - 1 : half;
  }
  const auto i = static_cast<uint32_t>(first - cdf.data());
  const double lo = i == 0 ? 0.0 : cdf[i - 1];
  return {i, clampRemainder((u - lo) / (cdf[i] - lo))};
}

void buildGuide(std::span<const double> cdf, std::span<uint32_t> guide) {
  LUXFIELD_CHECK(guide.size() == cdf.size());
  const size_t n = cdf.size();
  size_t i = 0;
  for (size_t k = 0; k < n; ++k) {
    const double threshold = static_cast<double>(k) / static_cast<double>(n);
    while (i + 1 < n && cdf[i] <= threshold) ++i;
    guide[k] = static_cast<uint32_t>(i);
  }
}

DiscreteSample sampleGuided(std::span<const double> cdf, std::span<const uint32_t> guide,
                            double u) {
  const size_t n = cdf.size();
  const size_t k = std::min(n - 1, static_cast<size_t>(u * static_cast<double>(n)));
  uint32_t i = guide[k];
  while (i + 1 < n && cdf[i] <= u) ++i;
  const double lo = i == 0 ? 0.0 : cdf[i - 1];
  return {i, clampRemainder((u - lo) / (cdf[i] - lo))};
}

namespace {

// Vose's construction on the scaled probabilities q_i = n p_i (in double while the table is
// built), with worklists of the entries below and above 1.
void vose(std::vector<double>& q, std::span<AliasEntry> table) {
  const size_t n = q.size();
  thread_local std::vector<uint32_t> small, large;
  small.clear();
  large.clear();
  for (size_t i = 0; i < n; ++i) {
    table[i].alias = static_cast<uint32_t>(i);
    (q[i] < 1 ? small : large).push_back(static_cast<uint32_t>(i));
  }
  while (!small.empty() && !large.empty()) {
    const uint32_t s = small.back(), l = large.back();
    small.pop_back();
    table[s].alias = l;
    q[l] -= 1 - q[s];
    if (q[l] < 1) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What is left is 1 up to rounding.
  for (uint32_t i : large) q[i] = 1;
  for (uint32_t i : small) q[i] = 1;
  for (size_t i = 0; i < n; ++i) table[i].probability = static_cast<float>(q[i]);
}

}  // namespace

void buildAlias(std::span<const double> cdf, std::span<AliasEntry> table) {
  const size_t n = cdf.size();
  LUXFIELD_CHECK(table.size() == n);
  thread_local std::vector<double> q;
  q.resize(n);
  for (size_t i = 0; i < n; ++i)
    q[i] = pmfFromCumulative(cdf, static_cast<uint32_t>(i)) * static_cast<double>(n);
  vose(q, table);
}

double buildAliasFromWeights(std::span<const double> weights, std::span<AliasEntry> table) {
  const size_t n = weights.size();
  LUXFIELD_CHECK(table.size() == n && n > 0);
  double total = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i]))
      fail("distribution: weight {} is {}", i, weights[i]);
    total += weights[i];
  }
  thread_local std::vector<double> q;
  q.resize(n);
  const double scale = total > 0 ? static_cast<double>(n) / total : 0;
  for (size_t i = 0; i < n; ++i) q[i] = total > 0 ? weights[i] * scale : 1.0;
  vose(q, table);
  return total;
}

double invertCumulative(std::span<const double> cdf, uint32_t index, double remainder) {
  const double lo = index == 0 ? 0.0 : cdf[index - 1];
  return lo + remainder * (cdf[index] - lo);
}

Distribution1D::Distribution1D(std::span<const double> weights, Lookup lookup) : lookup_(lookup) {
  if (weights.empty()) fail("distribution: no weights");
  if (weights.size() > UINT32_MAX) fail("distribution: {} weights is too many", weights.size());
  cdf_.resize(weights.size());
  total_ = buildCumulative(weights, cdf_);
  if (lookup == Lookup::Inverted) {
    guide_.resize(cdf_.size());
    buildGuide(cdf_, guide_);
  } else if (lookup == Lookup::Alias) {
    alias_.resize(cdf_.size());
    buildAlias(cdf_, alias_);
  }
}

DiscreteSample Distribution1D::sample(double u) const {
  switch (lookup_) {
    case Lookup::Binary:
      return sampleBinary(cdf_, u);
    case Lookup::Inverted:
      return sampleGuided(cdf_, guide_, u);
    case Lookup::Alias:
      return sampleAlias(alias_, u);
  }
  return {};
}

}  // namespace luxfield
