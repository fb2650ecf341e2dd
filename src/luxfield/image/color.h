// Linear RGB: the one type for every radiometric triple (radiance, irradiance, flux, power,
// reflectance), from the luminaire models and the light field's coefficients to the renderer.
// Random triples are not colours: they are Uniform3 (util/warp.h).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>

#include <nlohmann/json.hpp>

#include "luxfield/image/image.h"

namespace luxfield {

struct Color {
  double r = 0, g = 0, b = 0;
  constexpr Color() = default;
  constexpr Color(double r_, double g_, double b_) : r(r_), g(g_), b(b_) {}
  constexpr explicit Color(double v) : r(v), g(v), b(v) {}
  explicit Color(const std::array<double, 3>& a) : r(a[0]), g(a[1]), b(a[2]) {}
  // Channel c (0 red, 1 green, 2 blue).
  constexpr double operator[](size_t c) const { return c == 0 ? r : c == 1 ? g : b; }
  constexpr double& operator[](size_t c) { return c == 0 ? r : c == 1 ? g : b; }
  std::array<double, 3> array() const { return {r, g, b}; }
  constexpr bool operator==(const Color&) const = default;
  constexpr Color operator+(Color o) const { return {r + o.r, g + o.g, b + o.b}; }
  constexpr Color operator-(Color o) const { return {r - o.r, g - o.g, b - o.b}; }
  constexpr Color operator*(Color o) const { return {r * o.r, g * o.g, b * o.b}; }
  constexpr Color operator*(double s) const { return {r * s, g * s, b * s}; }
  constexpr Color operator/(double s) const { return {r / s, g / s, b / s}; }
  constexpr Color operator-() const { return {-r, -g, -b}; }
  constexpr Color& operator+=(Color o) {
    r += o.r;
    g += o.g;
    b += o.b;
    return *this;
  }
  constexpr Color& operator-=(Color o) {
    r -= o.r;
    g -= o.g;
    b -= o.b;
    return *this;
  }
  constexpr Color& operator*=(Color o) {
    r *= o.r;
    g *= o.g;
    b *= o.b;
    return *this;
  }
  constexpr Color& operator*=(double s) {
    r *= s;
    g *= s;
    b *= s;
    return *this;
  }
  constexpr Color positivePart() const {
    return {std::max(r, 0.0), std::max(g, 0.0), std::max(b, 0.0)};
  }
  constexpr double max() const { return std::max({r, g, b}); }
  constexpr double mean() const { return (r + g + b) / 3; }
  constexpr double luminance() const { return luxfield::luminance(r, g, b); }
  constexpr bool isBlack() const { return r == 0 && g == 0 && b == 0; }
};
constexpr Color operator*(double s, Color c) { return c * s; }
// As JSON: [r, g, b].
inline void to_json(nlohmann::json& j, const Color& c) {
  j = nlohmann::json::array({c.r, c.g, c.b});
}

}  // namespace luxfield
