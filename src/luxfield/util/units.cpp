#include "luxfield/util/units.h"

#include <charconv>
#include <cmath>
#include <limits>

#include "luxfield/util/error.h"

namespace luxfield {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Parses the leading number of s; returns the rest in `rest`.
bool leadingNumber(std::string_view s, double& value, std::string_view& rest) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr == s.data()) return false;
  rest = s.substr(static_cast<size_t>(ptr - s.data()));
  return std::isfinite(value);
}

struct Unit {
  std::string_view name;
  double metres;
};
constexpr Unit kUnits[] = {{"m", 1.0},          {"cm", 1e-2}, {"mm", 1e-3},   {"um", 1e-6},
                           {"\xc2\xb5m", 1e-6}, {"nm", 1e-9}, {"in", 0.0254}, {"ft", 0.3048}};

}  // namespace

double parseNumber(std::string_view text, std::string_view what) {
  const std::string_view s = trim(text);
  double v = 0;
  std::string_view rest;
  if (!leadingNumber(s, v, rest) || !trim(rest).empty())
    fail("{}: '{}' is not a number", what, text);
  return v;
}

double parseAngle(std::string_view text, std::string_view what) {
  const std::string_view s = trim(text);
  double v = 0;
  std::string_view rest;
  if (!leadingNumber(s, v, rest)) fail("{}: '{}' is not an angle (write e.g. 1deg)", what, text);
  const std::string_view unit = trim(rest);
  if (unit == "deg" || unit == "\xc2\xb0") return v * 3.14159265358979323846 / 180;
  if (unit == "rad") return v;
  if (unit.empty()) fail("{}: '{}' has no unit (write e.g. {}deg or {}rad)", what, text, s, s);
  fail("{}: unknown angle unit '{}' in '{}' (use deg or rad)", what, unit, text);
}

double parseQuantity(std::string_view text, std::string_view unit, std::string_view what) {
  const std::string_view s = trim(text);
  double v = 0;
  std::string_view rest;
  if (!leadingNumber(s, v, rest) || trim(rest) != unit)
    fail("{}: '{}' is not a value in {} (write e.g. 250{})", what, text, unit, unit);
  return v;
}

double parseLength(std::string_view text, std::string_view what) {
  const std::string_view s = trim(text);
  double v = 0;
  std::string_view rest;
  if (!leadingNumber(s, v, rest)) fail("{}: '{}' is not a length (write e.g. 30mm)", what, text);
  const std::string_view unit = trim(rest);
  if (unit.empty())
    fail("{}: '{}' has no unit (write e.g. {}mm or {}m)", what, text, trim(text), trim(text));
  for (const Unit& u : kUnits)
    if (unit == u.name) return v * u.metres;
  fail("{}: unknown length unit '{}' in '{}' (use m, cm, mm, um, nm, in or ft)", what, unit, text);
}

double parsePositiveLength(std::string_view text, std::string_view what) {
  const double v = parseLength(text, what);
  if (!(v > 0)) fail("{}: length must be positive, got '{}'", what, text);
  return v;
}

std::pair<double, double> parseLengthPair(std::string_view text, std::string_view what) {
  const size_t x = text.find('x');
  if (x == std::string_view::npos)
    fail("{}: '{}' is not a size (write WIDTHxHEIGHT, e.g. 27.15mmx18.1mm)", what, text);
  return {parsePositiveLength(text.substr(0, x), what),
          parsePositiveLength(text.substr(x + 1), what)};
}

std::pair<int, int> parseCountPair(std::string_view text, std::string_view what, int max) {
  auto one = [&](std::string_view part) {
    part = trim(part);
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (ec == std::errc::result_out_of_range ||
        (ec == std::errc() && ptr == part.data() + part.size() && v > max))
      fail("{}: '{}' is more than {} (the largest allowed)", what, text, max);
    if (ec != std::errc() || ptr != part.data() + part.size() || part.empty())
      fail("{}: '{}' is not a count (write e.g. 41x41)", what, text);
    if (v < 1) fail("{}: counts must be at least 1, got '{}'", what, text);
    return static_cast<int>(v);
  };
  const size_t x = text.find('x');
  if (x == std::string_view::npos) {
    const int n = one(text);
    return {n, n};
  }
  return {one(text.substr(0, x)), one(text.substr(x + 1))};
}

double parseRatio(std::string_view text, std::string_view what) {
  const size_t colon = text.find(':');
  if (colon == std::string_view::npos)
    fail("{}: '{}' is not a ratio (write e.g. 1:50000)", what, text);
  const double a = parseNumber(text.substr(0, colon), what);
  const double b = parseNumber(text.substr(colon + 1), what);
  if (!(a > 0) || !(b > a)) fail("{}: ratio '{}' must be 1:N with N > 1", what, text);
  return b / a;
}

std::string formatLength(double metres) {
  const double a = std::abs(metres);
  if (a == 0) return "0 m";
  if (a >= 1) return fmt::format("{:.4g} m", metres);
  if (a >= 1e-3) return fmt::format("{:.4g} mm", metres * 1e3);
  if (a >= 1e-6) return fmt::format("{:.4g} um", metres * 1e6);
  return fmt::format("{:.4g} nm", metres * 1e9);
}

}  // namespace luxfield
