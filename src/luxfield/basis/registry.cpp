// The basis registry: adding a basis is one line here (plus its .h/.cpp and test).
#include <functional>
#include <utility>

#include "luxfield/basis/basis.h"
#include "luxfield/basis/bellq.h"
#include "luxfield/basis/box.h"
#include "luxfield/basis/hat.h"
#include "luxfield/util/error.h"

#include <fmt/ranges.h>

namespace luxfield {
namespace {

const std::vector<std::pair<std::string, std::function<Basis1D()>>>& registry() {
  static const std::vector<std::pair<std::string, std::function<Basis1D()>>> r = {
      {"box", makeBoxBasis},
      {"hat", makeHatBasis},
      {"bellq", makeBellqBasis},
  };
  return r;
}

}  // namespace

std::vector<std::string> basisNames() {
  std::vector<std::string> names;
  for (const auto& [name, make] : registry()) names.push_back(name);
  return names;
}

Basis1D makeBasis(const std::string& name) {
  for (const auto& [n, make] : registry())
    if (n == name) return make();
  fail("unknown basis '{}' (known: {})", name, fmt::join(basisNames(), ", "));
}

std::string toString(DualCriterion c) {
  switch (c) {
    case DualCriterion::MinNorm: return "min-norm";
    case DualCriterion::Smooth: return "smooth";
    case DualCriterion::Smoothest: return "smoothest";
  }
  return "?";
}

DualCriterion parseDualCriterion(const std::string& name) {
  for (DualCriterion c : {DualCriterion::MinNorm, DualCriterion::Smooth, DualCriterion::Smoothest})
    if (toString(c) == name) return c;
  fail("unknown dual criterion '{}' (known: min-norm, smooth, smoothest)", name);
}

}  // namespace luxfield
