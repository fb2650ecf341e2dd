// Parsing of quantities at the edges (CLI, JSON). Internally every length is SI metres.
// A length must carry its unit: "30mm", "0.75m", "2in", "5.068 mm". Accepted units:
// m, cm, mm, um (or µm), nm, in, ft.
#pragma once

#include "luxfield/util/limits.h"

#include <string>
#include <string_view>
#include <utility>

namespace luxfield {

// `what` names the option or key in error messages ("--dual-width").
double parseLength(std::string_view text, std::string_view what = "length");
double parsePositiveLength(std::string_view text, std::string_view what = "length");
// "27.15mmx18.1mm" -> {0.02715, 0.0181}; both parts need units, both must be > 0.
std::pair<double, double> parseLengthPair(std::string_view text, std::string_view what = "size");
// "41x41" -> {41, 41}; a single "41" means 41x41. Both must be in [1, max].
std::pair<int, int> parseCountPair(std::string_view text, std::string_view what = "count",
                                   int max = kMaxImageSide);
// "1:50000" -> 50000 (the second number over the first), must be > 1.
double parseRatio(std::string_view text, std::string_view what = "ratio");
// Plain number (no unit) with the same strictness: no trailing garbage, finite.
double parseNumber(std::string_view text, std::string_view what = "number");
// An angle with its unit ("1deg", "0.5°", "0.01rad"), in radians.
double parseAngle(std::string_view text, std::string_view what = "angle");
// A number followed by exactly `unit` ("250lm"), e.g. a luminous flux.
double parseQuantity(std::string_view text, std::string_view unit, std::string_view what);

// Human-readable length with a sensible unit: 0.03 -> "30 mm", 1.2 -> "1.2 m".
std::string formatLength(double metres);

}  // namespace luxfield
