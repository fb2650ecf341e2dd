#include "luxfield/sampling/distribution.h"

#include <algorithm>
#include <cmath>

#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"

namespace luxfield {

namespace {
constexpr double kOneBelow = 1.0 - 0x1.0p-53;
double clampRemainder(double r) { return std::clamp(r, 0.0, kOneBelow); }
}  // namespace

constexpr EnumNames<Lookup, 3> kLookupNames{
    "lookup", {{{Lookup::Binary, "binary"}, {Lookup::Inverted, "inverted"}, {Lookup::Alias, "alias"}}}};
std::string toString(Lookup l) { return kLookupNames.name(l); }
Lookup parseLookup(const std::string& s) { return kLookupNames.parse(s); }

double buildCumulative(std::span<const double> weights, std::span<double> cdf) {
  LUXFIELD_CHECK(weights.size() == cdf.size() && !cdf.empty());
  double total = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0) || !std::isfinite(weights[i])) fail("distribution: weight {} is {}", i, weights[i]);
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

DiscreteSample sampleGuided(std::span<const double> cdf, std::span<const uint32_t> guide, double u) {
  const size_t n = cdf.size();
  const size_t k = std::min(n - 1, static_cast<size_t>(u * static_cast<double>(n)));
  uint32_t i = guide[k];
  while (i + 1 < n && cdf[i] <= u) ++i;
  const double lo = i == 0 ? 0.0 : cdf[i - 1];
  return {i, clampRemainder((u - lo) / (cdf[i] - lo))};
}

void buildAlias(std::span<const double> cdf, std::span<float> probability, std::span<uint32_t> alias) {
  const size_t n = cdf.size();
  LUXFIELD_CHECK(probability.size() == n && alias.size() == n);
  // Vose: scaled probabilities q_i = n p_i (in double while the table is built), worklists of
  // the entries below and above 1.
  thread_local std::vector<uint32_t> small, large;
  thread_local std::vector<double> q;
  small.clear();
  large.clear();
  q.resize(n);
  for (size_t i = 0; i < n; ++i) {
    q[i] = pmfFromCumulative(cdf, static_cast<uint32_t>(i)) * static_cast<double>(n);
    alias[i] = static_cast<uint32_t>(i);
    (q[i] < 1 ? small : large).push_back(static_cast<uint32_t>(i));
  }
  while (!small.empty() && !large.empty()) {
    const uint32_t s = small.back(), l = large.back();
    small.pop_back();
    alias[s] = l;
    q[l] -= 1 - q[s];
    if (q[l] < 1) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What is left is 1 up to rounding.
  for (uint32_t i : large) q[i] = 1;
  for (uint32_t i : small) q[i] = 1;
  for (size_t i = 0; i < n; ++i) probability[i] = static_cast<float>(q[i]);
}

DiscreteSample sampleAlias(std::span<const float> probability, std::span<const uint32_t> alias, double u) {
  const size_t n = probability.size();
  const double x = u * static_cast<double>(n);
  const size_t i = std::min(n - 1, static_cast<size_t>(x));
  const double f = x - static_cast<double>(i), q = probability[i];
  // Selected without a branch (f < q is a coin toss).
  const bool own = f < q;
  const uint32_t to = alias[i];
  return {own ? static_cast<uint32_t>(i) : to, clampRemainder(own ? f / q : (f - q) / (1 - q))};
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
    table_.resize(cdf_.size());
    buildGuide(cdf_, table_);
  } else if (lookup == Lookup::Alias) {
    table_.resize(cdf_.size());
    probability_.resize(cdf_.size());
    buildAlias(cdf_, probability_, table_);
  }
}

DiscreteSample Distribution1D::sample(double u) const {
  switch (lookup_) {
    case Lookup::Binary: return sampleBinary(cdf_, u);
    case Lookup::Inverted: return sampleGuided(cdf_, table_, u);
    case Lookup::Alias: return sampleAlias(probability_, table_, u);
  }
  return {};
}

}  // namespace luxfield
