// The basis registry: adding a basis is one line here (plus its .h/.cpp and test).
#include <functional>
#include <utility>

#include "luxfield/basis/basis.h"
#include "luxfield/basis/bellq.h"
#include "luxfield/basis/box.h"
#include "luxfield/basis/hat.h"
#include "luxfield/util/enums.h"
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

constexpr EnumNames<DualCriterion, 3> kDualCriterionNames{
    "dual criterion",
    {{{DualCriterion::MinNorm, "min-norm"},
      {DualCriterion::Smooth, "smooth"},
      {DualCriterion::Smoothest, "smoothest"}}}};
std::string toString(DualCriterion c) { return kDualCriterionNames.name(c); }
DualCriterion parseDualCriterion(const std::string& name) {
  return kDualCriterionNames.parse(name);
}

}  // namespace luxfield
