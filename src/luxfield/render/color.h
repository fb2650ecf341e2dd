// Linear RGB radiometric quantities in the renderer.
#pragma once

#include <algorithm>
#include <array>

#include "luxfield/image/image.h"

namespace luxfield {

struct Color {
  double r = 0, g = 0, b = 0;
  constexpr Color() = default;
  constexpr Color(double r_, double g_, double b_) : r(r_), g(g_), b(b_) {}
  constexpr explicit Color(double v) : r(v), g(v), b(v) {}
  explicit Color(const std::array<double, 3>& a) : r(a[0]), g(a[1]), b(a[2]) {}
  constexpr Color operator+(Color o) const { return {r + o.r, g + o.g, b + o.b}; }
  constexpr Color operator-(Color o) const { return {r - o.r, g - o.g, b - o.b}; }
  constexpr Color operator*(Color o) const { return {r * o.r, g * o.g, b * o.b}; }
  constexpr Color operator*(double s) const { return {r * s, g * s, b * s}; }
  constexpr Color operator/(double s) const { return {r / s, g / s, b / s}; }
  constexpr Color& operator+=(Color o) { r += o.r; g += o.g; b += o.b; return *this; }
  constexpr Color& operator*=(Color o) { r *= o.r; g *= o.g; b *= o.b; return *this; }
  constexpr Color& operator*=(double s) { r *= s; g *= s; b *= s; return *this; }
  constexpr double max() const { return std::max({r, g, b}); }
  constexpr double mean() const { return (r + g + b) / 3; }
  constexpr double luminance() const { return luxfield::luminance(r, g, b); }
  constexpr bool isBlack() const { return r == 0 && g == 0 && b == 0; }
};
constexpr Color operator*(double s, Color c) { return c * s; }

}  // namespace luxfield
