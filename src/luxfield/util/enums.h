// One mechanism for every enum a user spells: a table of its values' names, from which both
// directions come (toString and parse), and the one error for a name that is not in it.
//
//   constexpr EnumNames<Lookup, 3> kLookupNames{"lookup", {{{Lookup::Binary, "binary"}, ...}}};
//   kLookupNames.name(Lookup::Alias)  -> "alias"
//   kLookupNames.parse("fast")        -> ParameterError "lookup: unknown lookup 'fast' (use
//                                        binary, inverted or alias)"
//
// The quantity is named in the library's terms; the CLI maps it to its flag (ParameterError).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "luxfield/util/error.h"

namespace luxfield {

template <typename E, size_t N>
struct EnumNames {
  const char* quantity;
  std::array<std::pair<E, std::string_view>, N> names;

  std::string name(E value) const {
    for (const auto& [v, n] : names)
      if (v == value) return std::string(n);
    LUXFIELD_CHECK(false && "enum value without a name");
    return {};
  }
  E parse(std::string_view text) const {
    for (const auto& [v, n] : names)
      if (n == text) return v;
    failParameter(quantity, "unknown {} '{}' (use {})", quantity, text, choices());
  }
  // "a, b or c"
  std::string choices() const {
    std::string out;
    for (size_t i = 0; i < N; ++i) {
      if (i > 0) out += i + 1 == N ? " or " : ", ";
      out += names[i].second;
    }
    return out;
  }
};

}  // namespace luxfield
