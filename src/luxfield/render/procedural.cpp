// The built-in architectural models, in the spirit of the paper's Figures 10 and 14: a vaulted
// crypt (a hall of groin vaults on columns) and an arcaded cloister (a square courtyard with
// arches on columns and barrel-vaulted walks). Metres, y up, floor at y = 0.
#include <cmath>

#include "luxfield/render/scene.h"
#include "luxfield/util/error.h"

namespace luxfield {

namespace {

// A grid surface p(a, b) for a, b in [0, 1], n x m quads.
template <typename F>
void appendGrid(TriangleMesh& mesh, int n, int m, F&& p) {
  const auto base = static_cast<uint32_t>(mesh.positions.size());
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i)
      mesh.positions.push_back(p(static_cast<double>(i) / n, static_cast<double>(j) / m));
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = base + static_cast<uint32_t>(j * (n + 1) + i), b = a + 1,
                     c = a + static_cast<uint32_t>(n + 1), d = c + 1;
      mesh.indices.insert(mesh.indices.end(), {a, b, d, a, d, c});
    }
}

// A vertical cylinder, open ends.
void appendColumn(TriangleMesh& mesh, Vec3 base, double radius, double height, int segments) {
  appendGrid(mesh, segments, 1, [&](double a, double b) {
    const double phi = 2 * kPi * a;
    return base + Vec3(radius * std::cos(phi), b * height, radius * std::sin(phi));
  });
}

}  // namespace

TriangleMesh makeCrypt(double bay, int baysX, int baysZ, double height, int tess) {
  if (baysX < 1 || baysZ < 1 || baysX * baysZ > 400 || tess < 2 || tess > 256)
    fail("crypt: 1-400 bays and tessellation 2-256");
  TriangleMesh m;
  const double rise = 0.5 * bay, W = bay * baysX, D = bay * baysZ;
  auto vault = [&](double a, double b) {
    return height + rise * std::max(std::sqrt(std::max(0.0, 1 - a * a)),
                                    std::sqrt(std::max(0.0, 1 - b * b)));
  };
  // Floor.
  appendQuad(m, {0, 0, 0}, {0, 0, D}, {W, 0, 0});
  // Groin vaults.
  for (int bz = 0; bz < baysZ; ++bz)
    for (int bx = 0; bx < baysX; ++bx)
      appendGrid(m, tess, tess, [&](double a, double b) {
        const double x = (bx + a) * bay, z = (bz + b) * bay;
        return Vec3(x, vault(2 * a - 1, 2 * b - 1), z);
      });
  // Columns at the inner corners and along the walls.
  for (int j = 0; j <= baysZ; ++j)
    for (int i = 0; i <= baysX; ++i) appendColumn(m, {i * bay, 0, j * bay}, 0.08 * bay, height, 16);
  // Walls up to the arches of the outer bays.
  for (int k = 0; k < baysX; ++k) {
    for (double z : {0.0, D})
      appendGrid(m, tess, 1, [&](double a, double b) {
        const double x = (k + a) * bay;
        return Vec3(x, b * vault(2 * a - 1, 1), z);
      });
  }
  for (int k = 0; k < baysZ; ++k) {
    for (double x : {0.0, W})
      appendGrid(m, tess, 1, [&](double a, double b) {
        const double z = (k + a) * bay;
        return Vec3(x, b * vault(1, 2 * a - 1), z);
      });
  }
  return m;
}

TriangleMesh makeCloister(double side, int arches, double height, int tess) {
  if (arches < 1 || arches > 100 || tess < 2 || tess > 256)
    fail("cloister: 1-100 arches per side and tessellation 2-256");
  TriangleMesh m;
  const double walk = side / 6, inner = side - 2 * walk, span = inner / arches;
  const double r = 0.4 * span, spring = height - r - 0.15 * height, thick = 0.12 * walk;
  // Ground (walks and courtyard) and the outer walls.
  appendQuad(m, {0, 0, 0}, {0, 0, side}, {side, 0, 0});
  const double wallTop = height + walk / 2;
  appendQuad(m, {0, 0, 0}, {side, 0, 0}, {0, wallTop, 0});
  appendQuad(m, {0, 0, side}, {0, wallTop, 0}, {side, 0, 0});
  appendQuad(m, {0, 0, 0}, {0, wallTop, 0}, {0, 0, side});
  appendQuad(m, {side, 0, 0}, {0, 0, side}, {0, wallTop, 0});
  // Each side of the courtyard: an arcade along its inner edge and a barrel vault over the walk.
  // Side k runs along the local axis t from corner c with outward normal n (towards the wall).
  struct Side {
    Vec3 c, t, n;
  };
  const Side sides[4] = {{{walk, 0, walk}, {1, 0, 0}, {0, 0, -1}},
                         {{side - walk, 0, walk}, {0, 0, 1}, {1, 0, 0}},
                         {{side - walk, 0, side - walk}, {-1, 0, 0}, {0, 0, 1}},
                         {{walk, 0, side - walk}, {0, 0, -1}, {-1, 0, 0}}};
  for (const Side& s : sides) {
    auto at = [&](double along, double up, double out) {
      return s.c + s.t * along + Vec3(0, up, 0) + s.n * out;
    };
    for (int a = 0; a < arches; ++a) {
      const double x0 = a * span, xc = x0 + 0.5 * span;
      // Spandrel on both faces of the arcade wall: from the arch curve up to the wall top.
      for (double out : {0.0, thick})
        appendGrid(m, tess, 1, [&](double u, double v) {
          const double th = kPi * (1 - u);
          const Vec3 arch = at(xc + r * std::cos(th), spring + r * std::sin(th), out);
          const Vec3 top = at(x0 + u * span, height, out);
          // The parts beside the arch down to the springing line.
          return arch + (top - arch) * v;
        });
      // Piers between arches, below the springing line (both faces and the sides).
      for (double out : {0.0, thick})
        appendGrid(
            m, 1, 1,
            [&](double u, double v) { return at(x0 + u * (span / 2 - r), v * spring, out); }),
            appendGrid(m, 1, 1, [&](double u, double v) {
              return at(xc + r + u * (span / 2 - r), v * spring, out);
            });
      // The arch's soffit.
      appendGrid(m, tess, 1, [&](double u, double v) {
        const double th = kPi * (1 - u);
        return at(xc + r * std::cos(th), spring + r * std::sin(th), v * thick);
      });
      // A column at the arch's left pier.
      appendColumn(m, at(x0, 0, thick / 2) - Vec3(0, 0, 0), 0.25 * thick + 0.02, spring, 24);
      // The barrel vault over the walk, one bay per arch.
      appendGrid(m, tess / 2, tess, [&](double u, double v) {
        const double th = kPi * v;
        const double half = 0.5 * (walk - thick);
        return at(x0 + u * span, height + 0.6 * half * std::sin(th),
                  thick + half - half * std::cos(th));
      });
    }
  }
  return m;
}

}  // namespace luxfield
