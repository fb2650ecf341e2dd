// Small fixed-size vector maths, orthonormal frames and affine transforms (double precision).
// Lengths are SI metres throughout luxfield.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace luxfield {

inline constexpr double kPi = std::numbers::pi;

template <typename T>
struct Vec2T {
  T x = 0, y = 0;
  constexpr Vec2T() = default;
  constexpr Vec2T(T x_, T y_) : x(x_), y(y_) {}
  constexpr T operator[](int i) const { return i == 0 ? x : y; }
  constexpr T& operator[](int i) { return i == 0 ? x : y; }
  constexpr Vec2T operator+(Vec2T b) const { return {x + b.x, y + b.y}; }
  constexpr Vec2T operator-(Vec2T b) const { return {x - b.x, y - b.y}; }
  constexpr Vec2T operator-() const { return {-x, -y}; }
  constexpr Vec2T operator*(T s) const { return {x * s, y * s}; }
  constexpr Vec2T operator/(T s) const { return {x / s, y / s}; }
  constexpr Vec2T& operator+=(Vec2T b) {
    x += b.x;
    y += b.y;
    return *this;
  }
  constexpr Vec2T& operator-=(Vec2T b) {
    x -= b.x;
    y -= b.y;
    return *this;
  }
  constexpr Vec2T& operator*=(T s) {
    x *= s;
    y *= s;
    return *this;
  }
  constexpr bool operator==(const Vec2T&) const = default;
};

template <typename T>
struct Vec3T {
  T x = 0, y = 0, z = 0;
  constexpr Vec3T() = default;
  constexpr Vec3T(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3T operator+(Vec3T b) const { return {x + b.x, y + b.y, z + b.z}; }
  constexpr Vec3T operator-(Vec3T b) const { return {x - b.x, y - b.y, z - b.z}; }
  constexpr Vec3T operator-() const { return {-x, -y, -z}; }
  constexpr Vec3T operator*(T s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3T operator/(T s) const { return {x / s, y / s, z / s}; }
  constexpr Vec3T& operator+=(Vec3T b) {
    x += b.x;
    y += b.y;
    z += b.z;
    return *this;
  }
  constexpr Vec3T& operator-=(Vec3T b) {
    x -= b.x;
    y -= b.y;
    z -= b.z;
    return *this;
  }
  constexpr Vec3T& operator*=(T s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  constexpr bool operator==(const Vec3T&) const = default;
};

using Vec2 = Vec2T<double>;
using Vec3 = Vec3T<double>;

template <typename T>
constexpr Vec2T<T> operator*(T s, Vec2T<T> v) {
  return v * s;
}
template <typename T>
constexpr Vec3T<T> operator*(T s, Vec3T<T> v) {
  return v * s;
}
template <typename T>
constexpr T dot(Vec2T<T> a, Vec2T<T> b) {
  return a.x * b.x + a.y * b.y;
}
template <typename T>
constexpr T dot(Vec3T<T> a, Vec3T<T> b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
constexpr Vec3T<T> cross(Vec3T<T> a, Vec3T<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
T length(Vec2T<T> v) {
  return std::sqrt(dot(v, v));
}
template <typename T>
T length(Vec3T<T> v) {
  return std::sqrt(dot(v, v));
}
template <typename T>
Vec3T<T> normalize(Vec3T<T> v) {
  return v / length(v);
}

// Orthonormal frame around a unit normal n (Duff et al. 2017, "Building an orthonormal basis,
// revisited"): local (x, y, z) with z = n.
struct Frame {
  Vec3 s, t, n;
  Frame() : s(1, 0, 0), t(0, 1, 0), n(0, 0, 1) {}
  Frame(Vec3 s_, Vec3 t_, Vec3 n_) : s(s_), t(t_), n(n_) {}
  static Frame fromNormal(Vec3 n) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double b = n.x * n.y * a;
    return Frame(Vec3(1 + sign * n.x * n.x * a, sign * b, -sign * n.x),
                 Vec3(b, sign + n.y * n.y * a, -n.y), n);
  }
  Vec3 toLocal(Vec3 v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
  Vec3 toWorld(Vec3 v) const { return s * v.x + t * v.y + n * v.z; }
};

// Affine transform stored with its inverse. Names say both frames, e.g. worldFromLuminaire.
class Transform {
 public:
  using Matrix = std::array<std::array<double, 4>, 4>;
  Transform();  // identity
  explicit Transform(const Matrix& m);
  Transform(const Matrix& m, const Matrix& inv) : m_(m), inv_(inv) {}

  static Transform translate(Vec3 d);
  static Transform scale(Vec3 s);
  static Transform rotate(double angleRadians, Vec3 axis);
  // Camera-style: maps the local frame (z forward, y up) to world, placed at `eye`.
  static Transform lookAt(Vec3 eye, Vec3 target, Vec3 up);

  Transform operator*(const Transform& b) const;
  Transform inverse() const { return Transform(inv_, m_); }
  const Matrix& matrix() const { return m_; }

  Vec3 point(Vec3 p) const;
  Vec3 vector(Vec3 v) const;
  Vec3 normal(Vec3 n) const;  // transformed by the inverse transpose

 private:
  Matrix m_, inv_;
};

}  // namespace luxfield
