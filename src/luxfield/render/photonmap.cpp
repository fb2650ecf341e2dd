#include "luxfield/render/photonmap.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <mutex>
#include <queue>

#include "luxfield/render/pathtracer.h"
#include "luxfield/util/enums.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/qmc.h"

namespace luxfield {

constexpr EnumNames<DirectMode, 3> kDirectModeNames{
    "direct mode",
    {{{DirectMode::Map, "map"}, {DirectMode::Sample, "sample"}, {DirectMode::Guided, "guided"}}}};
std::string toString(DirectMode m) { return kDirectModeNames.name(m); }
DirectMode parseDirectMode(const std::string& s) { return kDirectModeNames.parse(s); }
constexpr EnumNames<DensityKernel, 3> kDensityKernelNames{
    "kernel",
    {{{DensityKernel::Box, "box"},
      {DensityKernel::Epanechnikov, "epanechnikov"},
      {DensityKernel::Cone, "cone"}}}};
DensityKernel parseDensityKernel(const std::string& s) { return kDensityKernelNames.parse(s); }
constexpr EnumNames<PhotonNumbers, 2> kPhotonNumberNames{
    "photon numbers",
    {{{PhotonNumbers::Random, "random"}, {PhotonNumbers::QuasiRandom, "quasi-random"}}}};
std::string toString(PhotonNumbers n) { return kPhotonNumberNames.name(n); }
PhotonNumbers parsePhotonNumbers(const std::string& s) { return kPhotonNumberNames.parse(s); }

// ---- the kd-tree -----------------------------------------------------------------------------

namespace {

// Octahedral encoding of a unit vector in 2 x 16 bits (Cigolle et al. 2014).
uint32_t encodeNormal(Vec3 n) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  double u = l1 > 0 ? n.x / l1 : 0, v = l1 > 0 ? n.y / l1 : 0;
  if (n.z < 0) {
    const double uu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1),
                 vv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    u = uu;
    v = vv;
  }
  auto q = [](double x) {
    return static_cast<uint32_t>(std::lround((std::clamp(x, -1.0, 1.0) * 0.5 + 0.5) * 65535));
  };
  return q(u) | (q(v) << 16);
}

Vec3 decodeNormal(uint32_t e) {
  const double u = (e & 0xffff) / 65535.0 * 2 - 1, v = (e >> 16) / 65535.0 * 2 - 1;
  Vec3 n(u, v, 1 - std::abs(u) - std::abs(v));
  if (n.z < 0) {
    const double x = (1 - std::abs(v)) * (u >= 0 ? 1 : -1),
                 y = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    n.x = x;
    n.y = y;
  }
  return normalize(n);
}

// Every photon counts (nearestAmong's skip).
constexpr auto kSkipNone = [](size_t, uint32_t) { return false; };

}  // namespace

namespace {

// The tree is built on compact items (float position and the photon's index, 16 bytes), not on the
// photons (104 bytes): the partitions move a sixth of the memory.
struct BuildItem {
  float p[3];
  uint32_t index;
};

// Balanced kd-tree in median order over items[lo, hi): the median on the widest axis of the
// range's bounding box at mid, the two halves below and above it; spans of at most `leaf` items
// are searched by a scan and stay as they are.
void buildTree(std::vector<BuildItem>& items, std::vector<uint8_t>& axes, size_t leaf, size_t lo,
               size_t hi) {
  if (hi - lo <= leaf) return;
  float a[3] = {1e30f, 1e30f, 1e30f}, b[3] = {-1e30f, -1e30f, -1e30f};
  for (size_t i = lo; i < hi; ++i)
    for (int k = 0; k < 3; ++k) {
      a[k] = std::min(a[k], items[i].p[k]);
      b[k] = std::max(b[k], items[i].p[k]);
    }
  const float ex = b[0] - a[0], ey = b[1] - a[1], ez = b[2] - a[2];
  const int axis = ex >= ey && ex >= ez ? 0 : ey >= ez ? 1 : 2;
  const size_t mid = lo + (hi - lo) / 2;
  std::nth_element(
      items.begin() + static_cast<long>(lo), items.begin() + static_cast<long>(mid),
      items.begin() + static_cast<long>(hi),
      [axis](const BuildItem& x, const BuildItem& y) { return x.p[axis] < y.p[axis]; });
  axes[mid] = static_cast<uint8_t>(axis);
  // The two halves are disjoint: large ones in parallel (the maps of millions of photons).
  if (hi - lo > (size_t{1} << 16)) {
    parallelInvoke([&] { buildTree(items, axes, leaf, lo, mid); },
                   [&] { buildTree(items, axes, leaf, mid + 1, hi); });
    return;
  }
  buildTree(items, axes, leaf, lo, mid);
  buildTree(items, axes, leaf, mid + 1, hi);
}

}  // namespace

PhotonMap::PhotonMap(std::vector<Photon> photons)
    : PhotonMap(std::span<const std::vector<Photon>>(&photons, 1)) {}

PhotonMap::PhotonMap(std::span<const std::vector<Photon>> parts) {
  std::vector<size_t> first(parts.size() + 1, 0);
  for (size_t k = 0; k < parts.size(); ++k) first[k + 1] = first[k] + parts[k].size();
  std::vector<Node> nodes(first.back());
  std::vector<Data> data(first.back());
  parallelFor(0, static_cast<int64_t>(parts.size()), [&](int64_t k) {
    const std::vector<Photon>& part = parts[static_cast<size_t>(k)];
    for (size_t j = 0; j < part.size(); ++j) {
      const Photon& p = part[j];
      const size_t i = first[static_cast<size_t>(k)] + j;
      nodes[i] = {{static_cast<float>(p.p.x), static_cast<float>(p.p.y), static_cast<float>(p.p.z)},
                  {static_cast<float>(p.d.x), static_cast<float>(p.d.y), static_cast<float>(p.d.z)},
                  0,
                  encodeNormal(p.n)};
      data[i] = {{static_cast<float>(p.power.r), static_cast<float>(p.power.g),
                  static_cast<float>(p.power.b)},
                 p.light};
    }
  });
  build(std::move(nodes), std::move(data));
}

void PhotonMap::build(std::vector<Node> nodes, std::vector<Data> data) {
  const size_t n = nodes.size();
  if (n >= (size_t{1} << 32)) fail("photon map: {} photons, at most 2^32 - 1", n);
  std::vector<BuildItem> items(n);
  parallelFor(
      0, static_cast<int64_t>(n),
      [&](int64_t j) {
        const size_t i = static_cast<size_t>(j);
        items[i] = {{nodes[i].p[0], nodes[i].p[1], nodes[i].p[2]}, static_cast<uint32_t>(i)};
      },
      65536);
  std::vector<uint8_t> axes(n, 0);
  buildTree(items, axes, kLeaf, 0, n);
  nodes_.resize(n);
  data_.resize(n);
  parallelFor(
      0, static_cast<int64_t>(n),
      [&](int64_t j) {
        const size_t i = static_cast<size_t>(j);
        nodes_[i] = nodes[items[i].index];
        nodes_[i].axis = axes[i];
        data_[i] = data[items[i].index];
      },
      65536);
}

Photon PhotonMap::photon(size_t i) const {
  const Node& nd = nodes_[i];
  return {{nd.p[0], nd.p[1], nd.p[2]}, direction(i), decodeNormal(nd.normal), power(i), light(i)};
}

// The photons within a radius that visit(i, dist2) shrinks as the search goes (to the k-th
// distance so far; a fixed radius when it returns r2): near side first, each pending far side kept
// with its splitting plane's distance and skipped when it is popped if the radius has shrunk
// below it by then (docs/PERFORMANCE.md: the cloister's rendering 1.2 times faster than
// testing it when pushed, and the k = 1 lookups no longer restart from the root in growing balls).
template <typename F>
void PhotonMap::shrinkingSearch(Vec3 x, double r2, F&& visit) const {
  struct Pending {
    size_t lo, hi;
    double plane2;
  };
  Pending stack[64];
  int top = 0;
  stack[top++] = {0, nodes_.size(), 0.0};
  const double q[3] = {x.x, x.y, x.z};
  auto dist2 = [&](const Node& nd) {
    const double dx = q[0] - nd.p[0], dy = q[1] - nd.p[1], dz = q[2] - nd.p[2];
    return dx * dx + dy * dy + dz * dz;
  };
  while (top > 0) {
    Pending f = stack[--top];
    if (f.plane2 > r2) continue;
    while (f.lo < f.hi) {
      if (f.hi - f.lo <= kLeaf) {  // a leaf: its nodes side by side in memory, scanned in turn
        for (size_t i = f.lo; i < f.hi; ++i)
          if (const double d2 = dist2(nodes_[i]); d2 <= r2) r2 = visit(i, d2);
        break;
      }
      const size_t mid = f.lo + (f.hi - f.lo) / 2;
      // Both children's nodes, known from the span alone: their loads overlap this node's.
      __builtin_prefetch(&nodes_[f.lo + (mid - f.lo) / 2]);
      __builtin_prefetch(&nodes_[mid + 1 + (f.hi - mid - 1) / 2]);
      const Node& nd = nodes_[mid];  // spans of more than kLeaf nodes: both halves are non-empty
      if (const double d2 = dist2(nd); d2 <= r2) r2 = visit(mid, d2);
      const double delta = q[nd.axis] - nd.p[nd.axis];
      if (delta * delta <= r2)
        stack[top++] =
            delta < 0 ? Pending{mid + 1, f.hi, delta * delta} : Pending{f.lo, mid, delta * delta};
      f = delta < 0 ? Pending{f.lo, mid, 0.0} : Pending{mid + 1, f.hi, 0.0};
    }
  }
}

// Which photons a search at a point of normal n counts.
struct PhotonMap::Filter {
  Filter(Vec3 normal, const DensityOptions& options)
      : n(normal),
        o(options),
        nx(static_cast<float>(n.x)),
        ny(static_cast<float>(n.y)),
        nz(static_cast<float>(n.z)) {}
  // The photon's direction against the normal: < 0 for photons arriving from the side n points to.
  float facing(const Node& nd) const { return nd.d[0] * nx + nd.d[1] * ny + nd.d[2] * nz; }
  // The photon's own surface agrees with the query's (both normals on the side light arrives from;
  // two-sided lookups accept either orientation).
  bool sameSurface(const Node& nd) const {
    if (o.minNormalCos <= -1) return true;
    const double c = dot(decodeNormal(nd.normal), n);
    return (o.oneSided ? c : std::abs(c)) >= o.minNormalCos;
  }
  // The photon counts in the estimate: from the query's side (one-sided) and of the same surface.
  bool counts(const Node& nd) const { return (!o.oneSided || facing(nd) < 0) && sameSurface(nd); }
  Vec3 n;
  const DensityOptions& o;
  float nx, ny, nz;
};

// The nearest one (final gathering's lookups, k = 1, 3D distance): one descent, near side first,
// each pending far side kept with its splitting plane's distance and skipped once the best
// distance is below it. The growing balls of nearest() would search again from the root for every
// doubling.
void PhotonMap::nearestOne(Vec3 x, Vec3 n, const DensityOptions& o, Neighbours& out) const {
  const double r2max = o.maxRadius * o.maxRadius;
  const Filter filter(n, o);
  double best2 = r2max;
  bool found = false;
  uint32_t best = 0;
  shrinkingSearch(x, r2max, [&](size_t i, double d2) {
    // Ties: the first one found stays.
    if ((found ? d2 < best2 : d2 <= best2) && filter.counts(nodes_[i])) {
      best2 = d2;
      best = static_cast<uint32_t>(i);
      found = true;
    }
    return best2;
  });
  out.radius2 = found ? best2 : r2max;
  if (found) {
    out.index.push_back(best);
    out.dist2.push_back(best2);
  }
}

void PhotonMap::nearest(Vec3 x, Vec3 n, const DensityOptions& o, Neighbours& out) const {
  out.index.clear();
  out.dist2.clear();
  out.radius2 = 0;
  if (nodes_.empty()) return;
  if (o.k <= 1 && !o.tangentPlane) {
    nearestOne(x, n, o, out);
    return;
  }
  const PhotonMap* const self[] = {this};
  out.radius2 = nearestAmong(self, x, n, o, kSkipNone, [&](size_t, uint32_t i, double d2, double) {
    out.dist2.push_back(d2);
    out.index.push_back(i);
  });
}

// The k nearest counted photons among the maps, as in one map of their union: each map searched
// in turn, from the radius the ones before it left. Calls found(map, index, distance^2, the
// estimate's radius^2) for each, nearest first, and returns the estimate's radius^2.
template <typename Skip, typename Found>
double PhotonMap::nearestAmong(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n,
                               const DensityOptions& o, Skip&& skip, Found&& found) {
  const size_t k = static_cast<size_t>(std::max(1, o.k));
  struct Entry {
    double d2;
    uint32_t map, index;
    bool operator<(const Entry& e) const {
      return d2 < e.d2 || (d2 == e.d2 && (map < e.map || (map == e.map && index < e.index)));
    }
  };
  thread_local std::vector<Entry> heap;  // a max-heap
  heap.clear();
  heap.reserve(k + 1);
  auto push = [&](double d2, size_t map, size_t i) {
    const Entry e{d2, static_cast<uint32_t>(map), static_cast<uint32_t>(i)};
    if (heap.size() < k) {
      heap.push_back(e);
      std::push_heap(heap.begin(), heap.end());
    } else if (d2 < heap.front().d2) {
      std::pop_heap(heap.begin(), heap.end());
      heap.back() = e;
      std::push_heap(heap.begin(), heap.end());
    }
  };
  const Filter filter(n, o);
  const double r2max = o.maxRadius * o.maxRadius;
  auto current = [&] { return heap.size() == k ? heap.front().d2 : r2max; };
  // Pass 1: the k nearest counted photons by 3D distance.
  for (size_t m = 0; m < maps.size(); ++m) {
    const PhotonMap& map = *maps[m];
    if (map.nodes_.empty()) continue;
    map.shrinkingSearch(x, current(), [&](size_t i, double d2) {
      if (filter.counts(map.nodes_[i]) && !skip(m, static_cast<uint32_t>(i))) push(d2, m, i);
      return current();
    });
  }
  if (o.tangentPlane && !heap.empty()) {
    // Pass 2: within 1.5 times that radius, the k nearest by the tangent-plane distance: each
    // photon moved along its direction onto the tangent plane at x (photons near grazing keep
    // their 3D distance). Collecting the candidates within 1.5 times the shrinking radius in pass
    // 1 instead was measured slower (it visits more while the radius is still large).
    const double R2 = std::min(r2max, 2.25 * current());
    heap.clear();
    const double minCos = std::max(1e-6, o.tangentMinCos);
    for (size_t m = 0; m < maps.size(); ++m) {
      const PhotonMap& map = *maps[m];
      if (map.nodes_.empty()) continue;
      map.shrinkingSearch(x, R2, [&](size_t i, double d2) {
        const Node& nd = map.nodes_[i];
        if (!filter.counts(nd) || skip(m, static_cast<uint32_t>(i))) return R2;
        const double dn = filter.facing(nd);
        double t2 = d2;
        if (std::abs(dn) > minCos) {
          const double vx = x.x - nd.p[0], vy = x.y - nd.p[1], vz = x.z - nd.p[2];
          const double alpha = (vx * n.x + vy * n.y + vz * n.z) / dn;
          t2 = alpha * alpha - 2 * alpha * (vx * nd.d[0] + vy * nd.d[1] + vz * nd.d[2]) + d2;
        }
        if (t2 <= R2) push(std::max(0.0, t2), m, i);
        return R2;
      });
    }
  }
  std::sort_heap(heap.begin(), heap.end());
  // Fewer than k photons within the largest radius: the estimate's area is the search disc
  // (otherwise an isolated photon close by would give an unbounded density). With k, the disc
  // reaches the k-th photon, which then lies on its edge and is left out: k / (pi r_k^2)
  // overestimates a uniform density by k / (k - 1) (1.6 % at k = 64), (k - 1) / (pi r_k^2) is
  // unbiased for it.
  const double radius2 = heap.size() < k ? r2max : heap.back().d2;
  if (heap.size() == k && k > 1) heap.pop_back();
  for (const Entry& e : heap) found(e.map, e.index, e.d2, radius2);
  return radius2;
}

Color PhotonMap::irradiance(Vec3 x, Vec3 n, const DensityOptions& o) const {
  const PhotonMap* const self[] = {this};
  return irradiance(self, x, n, o);
}

double PhotonMap::kernelWeight(DensityKernel kernel, double d2, double r2) {
  switch (kernel) {
    case DensityKernel::Box:
      return 1;
    case DensityKernel::Epanechnikov:
      return std::max(0.0, 2 * (1 - d2 / r2));
    case DensityKernel::Cone:
      return std::max(0.0, 3 * (1 - std::sqrt(d2 / r2)));
  }
  return 1;
}

template <typename Skip, typename Scale>
Color PhotonMap::irradianceAmong(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n,
                                 const DensityOptions& o, Skip&& skip, Scale&& scale) {
  Color sum;
  bool any = false;
  const double radius2 =
      nearestAmong(maps, x, n, o, skip, [&](size_t map, uint32_t i, double d2, double r2) {
        sum += maps[map]->power(i) * (scale(map) * kernelWeight(o.kernel, d2, r2));
        any = true;
      });
  return any && radius2 > 0 ? sum / (kPi * radius2) : Color{};
}

Color PhotonMap::irradiance(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n,
                            const DensityOptions& o) {
  return irradianceAmong(maps, x, n, o, kSkipNone, [](size_t) { return 1.0; });
}

Color PhotonMap::irradianceWithout(std::span<const PhotonMap* const> maps,
                                   std::span<const PhotonSubset> leftOut, Vec3 x, Vec3 n,
                                   const DensityOptions& o) {
  if (leftOut.size() != maps.size()) fail("photonmap: one subset for each map");
  return irradianceAmong(
      maps, x, n, o, [&](size_t map, uint32_t i) { return leftOut[map].contains(i); },
      [&](size_t map) { return 1 / (1 - leftOut[map].share()); });
}

PhotonSubset::PhotonSubset(double share, uint64_t salt) : share_(share), salt_(mixBits(salt)) {
  if (!(share >= 0 && share <= 0.5))
    failParameter("photon subset", "share {} is not in [0, 0.5]", share);
  below_ = static_cast<uint64_t>(std::ldexp(share, 64));  // at most 2^63
}

}  // namespace luxfield
