#include "luxfield/util/math.h"

#include <Eigen/Dense>

#include "luxfield/util/error.h"

namespace luxfield {
namespace {

Eigen::Matrix4d toEigen(const Transform::Matrix& m) {
  Eigen::Matrix4d e;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) e(i, j) = m[i][j];
  return e;
}

Transform::Matrix fromEigen(const Eigen::Matrix4d& e) {
  Transform::Matrix m{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[i][j] = e(i, j);
  return m;
}

Transform::Matrix identity() {
  Transform::Matrix m{};
  for (int i = 0; i < 4; ++i) m[i][i] = 1;
  return m;
}

}  // namespace

Transform::Transform() : m_(identity()), inv_(identity()) {}

Transform::Transform(const Matrix& m) : m_(m) {
  const Eigen::Matrix4d e = toEigen(m);
  Eigen::Matrix4d inv;
  bool invertible = false;
  e.computeInverseWithCheck(inv, invertible, 1e-300);
  if (!invertible) fail("transform is singular (not invertible)");
  inv_ = fromEigen(inv);
}

Transform Transform::translate(Vec3 d) {
  Matrix m = identity(), inv = identity();
  for (int i = 0; i < 3; ++i) {
    m[i][3] = d[i];
    inv[i][3] = -d[i];
  }
  return Transform(m, inv);
}

Transform Transform::scale(Vec3 s) {
  if (s.x == 0 || s.y == 0 || s.z == 0) fail("scale factors must be non-zero");
  Matrix m = identity(), inv = identity();
  for (int i = 0; i < 3; ++i) {
    m[i][i] = s[i];
    inv[i][i] = 1 / s[i];
  }
  return Transform(m, inv);
}

Transform Transform::rotate(double angle, Vec3 axis) {
  const Vec3 a = normalize(axis);
  const double c = std::cos(angle), s = std::sin(angle);
  Matrix m = identity();
  m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
  m[0][1] = a.x * a.y * (1 - c) - a.z * s;
  m[0][2] = a.x * a.z * (1 - c) + a.y * s;
  m[1][0] = a.x * a.y * (1 - c) + a.z * s;
  m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
  m[1][2] = a.y * a.z * (1 - c) - a.x * s;
  m[2][0] = a.x * a.z * (1 - c) - a.y * s;
  m[2][1] = a.y * a.z * (1 - c) + a.x * s;
  m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
  Matrix inv = identity();  // a rotation's inverse is its transpose
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) inv[i][j] = m[j][i];
  return Transform(m, inv);
}

Transform Transform::lookAt(Vec3 eye, Vec3 target, Vec3 up) {
  const Vec3 forward = target - eye;
  if (length(forward) == 0) fail("lookAt: eye and target coincide");
  const Vec3 z = normalize(forward);
  const Vec3 xRaw = cross(up, z);
  if (length(xRaw) == 0) fail("lookAt: up vector is parallel to the viewing direction");
  const Vec3 x = normalize(xRaw);
  const Vec3 y = cross(z, x);
  Matrix m = identity();
  for (int i = 0; i < 3; ++i) {
    m[i][0] = x[i];
    m[i][1] = y[i];
    m[i][2] = z[i];
    m[i][3] = eye[i];
  }
  return Transform(m);
}

Transform Transform::operator*(const Transform& b) const {
  return Transform(fromEigen(toEigen(m_) * toEigen(b.m_)),
                   fromEigen(toEigen(b.inv_) * toEigen(inv_)));
}

Vec3 Transform::point(Vec3 p) const {
  Vec3 r;
  for (int i = 0; i < 3; ++i) r[i] = m_[i][0] * p.x + m_[i][1] * p.y + m_[i][2] * p.z + m_[i][3];
  const double w = m_[3][0] * p.x + m_[3][1] * p.y + m_[3][2] * p.z + m_[3][3];
  return w == 1 ? r : r / w;
}

Vec3 Transform::vector(Vec3 v) const {
  Vec3 r;
  for (int i = 0; i < 3; ++i) r[i] = m_[i][0] * v.x + m_[i][1] * v.y + m_[i][2] * v.z;
  return r;
}

Vec3 Transform::normal(Vec3 n) const {
  Vec3 r;
  for (int i = 0; i < 3; ++i) r[i] = inv_[0][i] * n.x + inv_[1][i] * n.y + inv_[2][i] * n.z;
  return r;
}

}  // namespace luxfield
