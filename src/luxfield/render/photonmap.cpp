#include "luxfield/render/photonmap.h"

#include <algorithm>
#include <atomic>
#include <array>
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
    "direct mode", {{{DirectMode::Map, "map"}, {DirectMode::Sample, "sample"}, {DirectMode::Guided, "guided"}}}};
std::string toString(DirectMode m) { return kDirectModeNames.name(m); }
DirectMode parseDirectMode(const std::string& s) { return kDirectModeNames.parse(s); }
constexpr EnumNames<DensityKernel, 3> kDensityKernelNames{
    "kernel", {{{DensityKernel::Box, "box"}, {DensityKernel::Epanechnikov, "epanechnikov"}, {DensityKernel::Cone, "cone"}}}};
DensityKernel parseDensityKernel(const std::string& s) { return kDensityKernelNames.parse(s); }
constexpr EnumNames<PhotonNumbers, 2> kPhotonNumberNames{
    "photon numbers", {{{PhotonNumbers::Random, "random"}, {PhotonNumbers::QuasiRandom, "quasi-random"}}}};
std::string toString(PhotonNumbers n) { return kPhotonNumberNames.name(n); }
PhotonNumbers parsePhotonNumbers(const std::string& s) { return kPhotonNumberNames.parse(s); }

// ---- the kd-tree -----------------------------------------------------------------------------

namespace {

// Octahedral encoding of a unit vector in 2 x 16 bits (Cigolle et al. 2014).
uint32_t encodeNormal(Vec3 n) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  double u = l1 > 0 ? n.x / l1 : 0, v = l1 > 0 ? n.y / l1 : 0;
  if (n.z < 0) {
    const double uu = (1 - std::abs(v)) * (u >= 0 ? 1 : -1), vv = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
    u = uu;
    v = vv;
  }
  auto q = [](double x) { return static_cast<uint32_t>(std::lround((std::clamp(x, -1.0, 1.0) * 0.5 + 0.5) * 65535)); };
  return q(u) | (q(v) << 16);
}

Vec3 decodeNormal(uint32_t e) {
  const double u = (e & 0xffff) / 65535.0 * 2 - 1, v = (e >> 16) / 65535.0 * 2 - 1;
  Vec3 n(u, v, 1 - std::abs(u) - std::abs(v));
  if (n.z < 0) {
    const double x = (1 - std::abs(v)) * (u >= 0 ? 1 : -1), y = (1 - std::abs(u)) * (v >= 0 ? 1 : -1);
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
void buildTree(std::vector<BuildItem>& items, std::vector<uint8_t>& axes, size_t leaf, size_t lo, size_t hi) {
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
  std::nth_element(items.begin() + static_cast<long>(lo), items.begin() + static_cast<long>(mid), items.begin() + static_cast<long>(hi),
                   [axis](const BuildItem& x, const BuildItem& y) { return x.p[axis] < y.p[axis]; });
  axes[mid] = static_cast<uint8_t>(axis);
  // The two halves are disjoint: large ones in parallel (the maps of millions of photons).
  if (hi - lo > (size_t{1} << 16)) {
    parallelInvoke([&] { buildTree(items, axes, leaf, lo, mid); }, [&] { buildTree(items, axes, leaf, mid + 1, hi); });
    return;
  }
  buildTree(items, axes, leaf, lo, mid);
  buildTree(items, axes, leaf, mid + 1, hi);
}

}  // namespace

PhotonMap::PhotonMap(std::vector<Photon> photons) : PhotonMap(std::span<const std::vector<Photon>>(&photons, 1)) {}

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
                  0, encodeNormal(p.n)};
      data[i] = {{static_cast<float>(p.power.r), static_cast<float>(p.power.g), static_cast<float>(p.power.b)}, p.light};
    }
  });
  build(std::move(nodes), std::move(data));
}

void PhotonMap::build(std::vector<Node> nodes, std::vector<Data> data) {
  const size_t n = nodes.size();
  if (n >= (size_t{1} << 32)) fail("photon map: {} photons, at most 2^32 - 1", n);
  std::vector<BuildItem> items(n);
  parallelFor(0, static_cast<int64_t>(n), [&](int64_t j) {
    const size_t i = static_cast<size_t>(j);
    items[i] = {{nodes[i].p[0], nodes[i].p[1], nodes[i].p[2]}, static_cast<uint32_t>(i)};
  }, 65536);
  std::vector<uint8_t> axes(n, 0);
  buildTree(items, axes, kLeaf, 0, n);
  nodes_.resize(n);
  data_.resize(n);
  parallelFor(0, static_cast<int64_t>(n), [&](int64_t j) {
    const size_t i = static_cast<size_t>(j);
    nodes_[i] = nodes[items[i].index];
    nodes_[i].axis = axes[i];
    data_[i] = data[items[i].index];
  }, 65536);
}

Photon PhotonMap::photon(size_t i) const {
  const Node& nd = nodes_[i];
  return {{nd.p[0], nd.p[1], nd.p[2]}, direction(i), decodeNormal(nd.normal), power(i), light(i)};
}

// The photons within a radius that visit(i, dist2) shrinks as the search goes (to the k-th
// distance so far; a fixed radius when it returns r2): near side first, each pending far side kept
// with its splitting plane's distance and skipped when it is popped if the radius has shrunk
// below it by then (docs/PERFORMANCE.md, issue 20: the cloister's rendering 1.2 times faster than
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
      if (delta * delta <= r2) stack[top++] = delta < 0 ? Pending{mid + 1, f.hi, delta * delta} : Pending{f.lo, mid, delta * delta};
      f = delta < 0 ? Pending{f.lo, mid, 0.0} : Pending{mid + 1, f.hi, 0.0};
    }
  }
}

// Which photons a search at a point of normal n counts.
struct PhotonMap::Filter {
  Filter(Vec3 normal, const DensityOptions& options)
      : n(normal), o(options), nx(static_cast<float>(n.x)), ny(static_cast<float>(n.y)), nz(static_cast<float>(n.z)) {}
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
double PhotonMap::nearestAmong(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n, const DensityOptions& o, Skip&& skip,
                               Found&& found) {
  const size_t k = static_cast<size_t>(std::max(1, o.k));
  struct Entry {
    double d2;
    uint32_t map, index;
    bool operator<(const Entry& e) const { return d2 < e.d2 || (d2 == e.d2 && (map < e.map || (map == e.map && index < e.index))); }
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
    case DensityKernel::Box: return 1;
    case DensityKernel::Epanechnikov: return std::max(0.0, 2 * (1 - d2 / r2));
    case DensityKernel::Cone: return std::max(0.0, 3 * (1 - std::sqrt(d2 / r2)));
  }
  return 1;
}

template <typename Skip, typename Scale>
Color PhotonMap::irradianceAmong(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n, const DensityOptions& o, Skip&& skip,
                                 Scale&& scale) {
  Color sum;
  bool any = false;
  const double radius2 = nearestAmong(maps, x, n, o, skip, [&](size_t map, uint32_t i, double d2, double r2) {
    sum += maps[map]->power(i) * (scale(map) * kernelWeight(o.kernel, d2, r2));
    any = true;
  });
  return any && radius2 > 0 ? sum / (kPi * radius2) : Color{};
}

Color PhotonMap::irradiance(std::span<const PhotonMap* const> maps, Vec3 x, Vec3 n, const DensityOptions& o) {
  return irradianceAmong(maps, x, n, o, kSkipNone, [](size_t) { return 1.0; });
}

Color PhotonMap::irradianceWithout(std::span<const PhotonMap* const> maps, std::span<const PhotonSubset> leftOut, Vec3 x,
                                   Vec3 n, const DensityOptions& o) {
  if (leftOut.size() != maps.size()) fail("photonmap: one subset for each map");
  return irradianceAmong(
      maps, x, n, o, [&](size_t map, uint32_t i) { return leftOut[map].contains(i); },
      [&](size_t map) { return 1 / (1 - leftOut[map].share()); });
}

PhotonSubset::PhotonSubset(double share, uint64_t salt) : share_(share), salt_(mixBits(salt)) {
  if (!(share >= 0 && share <= 0.5)) failParameter("photon subset", "share {} is not in [0, 0.5]", share);
  below_ = static_cast<uint64_t>(std::ldexp(share, 64));  // at most 2^63
}

// ---- photon tracing --------------------------------------------------------------------------

namespace {

enum class MapKind { Direct, Global, Caustic };

// The stored photons, in blocks of emitted photons (the map is built from them in turn).
std::vector<std::vector<Photon>> traceMap(const Scene& scene, const Distribution1D& lights, MapKind kind, int64_t n,
                                          uint64_t seed, int maxDepth, PhotonNumbers numbers, Progress& progress) {
  if (n <= 0 || lights.size() == 0 || !(lights.total() > 0)) return {};
  if (numbers == PhotonNumbers::QuasiRandom && n > (int64_t{1} << 32))
    failParameter("photon numbers", "quasi-random photons are indexed in 32 bits: at most 2^32 a map, not {}", n);
  constexpr int64_t kBlock = 4096;
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<Photon>> parts(static_cast<size_t>(blocks));
  const uint64_t kindSeed = seed ^ mixBits(static_cast<uint64_t>(kind) + 0x70686f74);
  const SobolSequence sequence(mixBits(kindSeed ^ 0x7175617369ULL));
  parallelFor(0, blocks, [&](int64_t b) {
    Rng rng(kindSeed, static_cast<uint64_t>(b));
    std::vector<Photon>& stored = parts[static_cast<size_t>(b)];
    // The block's photons are emitted first, light by light in batches (a measured light field's
    // batched emission), then traced in turn.
    const int64_t first = b * kBlock, last = std::min(n, (b + 1) * kBlock);
    const size_t count = static_cast<size_t>(last - first);
    stored.reserve(count);  // a direct or caustic photon is stored at most once, a global one about as often
    std::vector<uint32_t> lightOf(count);
    std::vector<std::optional<LightEmission>> emitted(count);
    std::vector<size_t> perLight(lights.size() + 1, 0);
    // Picks and the lights' numbers: from the sequence, by the photon's index among all the map's
    // photons, or from a stream of their own; the bounces from rng.
    Rng emission(kindSeed ^ 0x656d6974u, static_cast<uint64_t>(b));
    // Dimensions 0-3 for the light's numbers (2 and 3 a light field's direction), 4 for the pick;
    // photon i takes the sequence's point i ^ (i >> 1) (Gray-code order: one direction number a
    // coordinate, SobolSequence::grayCodeRun).
    thread_local std::vector<double> quasi;
    if (numbers == PhotonNumbers::QuasiRandom) {
      quasi.resize(5 * count);
      for (int dim = 0; dim < 5; ++dim)
        sequence.grayCodeRun(static_cast<uint32_t>(first), dim, std::span(quasi).subspan(static_cast<size_t>(dim) * count, count));
    }
    const auto number = [&](size_t i, int dim) {
      return numbers == PhotonNumbers::QuasiRandom ? quasi[static_cast<size_t>(dim) * count + i] : emission.uniform();
    };
    for (size_t i = 0; i < count; ++i) {
      lightOf[i] = static_cast<uint32_t>(lights.sample(number(i, 4)).index);
      ++perLight[lightOf[i] + 1];
    }
    for (size_t l = 0; l < lights.size(); ++l) perLight[l + 1] += perLight[l];
    {
      std::vector<size_t> slot(count), next(perLight.begin(), perLight.end() - 1);
      std::vector<Uniform4> u(count);
      for (size_t i = 0; i < count; ++i) {
        slot[i] = next[lightOf[i]]++;
        u[slot[i]] = {number(i, 0), number(i, 1), number(i, 2), number(i, 3)};
      }
      std::vector<std::optional<LightEmission>> grouped(count);
      for (size_t l = 0; l < lights.size(); ++l) {
        const size_t at = perLight[l], size = perLight[l + 1] - perLight[l];
        if (size > 0)
          scene.lights[l]->sampleEmissions(std::span<const Uniform4>(u).subspan(at, size), emission,
                                           std::span(grouped).subspan(at, size));
      }
      for (size_t i = 0; i < count; ++i) emitted[i] = std::move(grouped[slot[i]]);
    }
    for (int64_t i = first; i < last; ++i) {
      const DiscreteSample pick{lightOf[static_cast<size_t>(i - first)], 0};
      const double sel = lights.pmf(pick.index);
      const std::optional<LightEmission>& e = emitted[static_cast<size_t>(i - first)];
      if (!e || e->power.isBlack()) continue;
      Color power = e->power / (static_cast<double>(n) * sel);
      Ray ray{spawnPoint(e->origin, e->direction, e->direction), e->direction, 0, 1e30};
      bool specularOnly = true;
      for (int depth = 0; depth < maxDepth; ++depth) {
        SurfaceHit h;
        double t = 0;
        if (!scene.intersect(ray, h, t)) break;
        if (h.light >= 0 || !h.material) break;  // absorbed by an emitter
        const Material* m = h.material;
        const Vec3 nrm = shadingNormal(h, ray.d);
        if (!m->delta()) {
          const Photon ph{h.p, ray.d, dot(h.ng, ray.d) < 0 ? h.ng : -h.ng, power, static_cast<int>(pick.index)};
          if (kind == MapKind::Direct) {
            if (depth == 0) stored.push_back(ph);
            break;
          }
          if (kind == MapKind::Caustic) {
            if (depth > 0 && specularOnly) stored.push_back(ph);
            break;
          }
          if (!specularOnly) stored.push_back(ph);  // global: after at least one diffuse bounce
          specularOnly = false;
        } else if (kind == MapKind::Direct) {
          break;
        }
        const Frame frame = Frame::fromNormal(nrm);
        const Vec3 wo = frame.toLocal(-ray.d);
        const std::optional<BsdfSample> bs = m->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
        if (!bs || !(bs->pdf > 0)) break;
        const Color next = power * bs->f * (std::abs(bs->wi.z) / bs->pdf * m->photonScale(wo, bs->wi));
        // Russian roulette on the change of power.
        const double q = std::min(1.0, next.max() / std::max(1e-300, power.max()));
        if (rng.uniform() >= q) break;
        power = next / q;
        const Vec3 dir = frame.toWorld(bs->wi);
        ray = spawnRay(h.p, h.ng, dir);
      }
    }
    progress.advance();
  });
  return parts;
}

}  // namespace

PhotonMaps tracePhotons(const Scene& scene, const PhotonCounts& counts, uint64_t seed, int maxDepth, PhotonNumbers numbers) {
  if (counts.direct < 0 || counts.global < 0 || counts.caustic < 0) fail("photons: counts must not be negative");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> w;
  for (const auto& l : scene.lights) w.push_back(std::max(0.0, l->power().luminance()));
  PhotonMaps maps;
  if (w.empty()) return maps;
  const Distribution1D lights(w, Lookup::Alias);
  const int64_t blocks = (counts.direct + 4095) / 4096 + (counts.global + 4095) / 4096 + (counts.caustic + 4095) / 4096;
  Progress progress("photons", blocks);
  maps.direct = PhotonMap(traceMap(scene, lights, MapKind::Direct, counts.direct, seed, maxDepth, numbers, progress));
  maps.global = PhotonMap(traceMap(scene, lights, MapKind::Global, counts.global, seed, maxDepth, numbers, progress));
  maps.caustic = PhotonMap(traceMap(scene, lights, MapKind::Caustic, counts.caustic, seed, maxDepth, numbers, progress));
  progress.done();
  maps.emitted = counts.direct + counts.global + counts.caustic;
  maps.emitSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return maps;
}

// ---- final gathering's points ------------------------------------------------------------------

IrradiancePoints::IrradiancePoints(const PhotonMaps& maps, size_t points, double globalShare, const DensityOptions& density)
    : lookup_(density) {
  // The nearest point on the same side, by 3D distance.
  lookup_.k = 1;
  lookup_.tangentPlane = false;
  const PhotonMap* const all[] = {&maps.direct, &maps.global, &maps.caustic};
  // The subsets: a share of the points from the global map, the rest from the direct and caustic
  // maps. The direct map's photons crowd into the lit patches, so points taken from all photons
  // alike leave the surfaces lit only indirectly with few, and a gather ray that hits one there
  // finds its nearest point in the light beside it (docs/PHOTONS.md: the cloister's dim regions
  // +20-30 % with 11 % of the points from the global map, its worst region 3.4 % -> 2.6 % with
  // half). At most a quarter of a map's photons are points, so the estimates keep 3/4 of them.
  constexpr double kMaxShare = 0.25;
  const size_t others = maps.direct.size() + maps.caustic.size(), global = maps.global.size();
  const double toGlobal = global == 0 ? 0 : others == 0 ? 1 : std::clamp(globalShare, 0.0, 1.0);
  auto share = [&](size_t photons, double want) {
    if (photons == 0) return 0.0;
    if (points == 0) return kMaxShare;
    return std::min(kMaxShare, want * static_cast<double>(points) / static_cast<double>(photons));
  };
  const double shareOthers = share(others, 1 - toGlobal), shareGlobal = share(global, toGlobal);
  const PhotonSubset subsets[3] = {PhotonSubset(shareOthers, 0x706f696e74730001ULL), PhotonSubset(shareGlobal, 0x706f696e74730002ULL),
                                   PhotonSubset(shareOthers, 0x706f696e74730003ULL)};
  std::vector<Photon> pts;
  size_t first[4] = {0, 0, 0, 0};  // map m's points: [first[m], first[m + 1])
  for (size_t m = 0; m < 3; ++m) {
    for (uint32_t i = 0; i < all[m]->size(); ++i)
      if (subsets[m].contains(i)) pts.push_back(all[m]->photon(i));
    first[m + 1] = pts.size();
  }
  // Each point's irradiance is that of the three maps' photons outside the subsets, searched
  // among them as in their union, the point's own map first: its photons are the ones close by,
  // so the search of the others starts from a small radius (in the cloister 2.6 s; the direct
  // map first, 7.7 s; building the union's tree instead, 3.8 s more).
  const size_t orders[3][3] = {{0, 1, 2}, {1, 0, 2}, {2, 0, 1}};
  for (size_t m = 0; m < 3; ++m) {
    const PhotonMap* const ordered[3] = {all[orders[m][0]], all[orders[m][1]], all[orders[m][2]]};
    const PhotonSubset leftOut[3] = {subsets[orders[m][0]], subsets[orders[m][1]], subsets[orders[m][2]]};
    parallelFor(static_cast<int64_t>(first[m]), static_cast<int64_t>(first[m + 1]), [&](int64_t i) {
      Photon& p = pts[static_cast<size_t>(i)];
      p.power = PhotonMap::irradianceWithout(ordered, leftOut, p.p, p.n, density);
      p.d = -p.n;  // one-sided lookups then require matching normals
    }, 256);
  }
  points_ = PhotonMap(std::move(pts));
}

Color IrradiancePoints::lookup(Vec3 x, Vec3 n) const {
  thread_local PhotonMap::Neighbours nb;
  points_.nearest(x, n, lookup_, nb);
  return nb.index.empty() ? Color{} : points_.power(nb.index[0]);
}

// ---- rendering -------------------------------------------------------------------------------

namespace {

// Photons whose own surface normal is within 60 degrees of the query's count as the same surface
// in the direct and caustic maps' estimates at edges (facets of a tessellated curve and a disc
// across a sphere of radius down to the disc's pass; faces meeting at a right angle do not).
constexpr double kSameSurfaceCos = 0.5;

class PhotonRenderer {
 public:
  PhotonRenderer(const Scene& scene, const PhotonMaps& maps, const PhotonRenderOptions& o)
      : scene_(scene), maps_(maps), o_(o), sharp_(o.density) {
    if (o.directRadius > 0) sharp_.maxRadius = o.directRadius;
    for (size_t i = 0; i < scene.lights.size(); ++i)
      if (!scene.lights[i]->pathTraceable() && o.direct != DirectMode::Map)
        failParameter("direct mode", "lights[{}] ({}) can only be emitted: direct light from the direct photon map (map) is the only mode for it", i, scene.lights[i]->kind());
  }

  void precompute() { irradiance_ = IrradiancePoints(maps_, o_.irradiancePoints, o_.irradianceGlobalShare, o_.density); }

  // Radiance estimate f * power / (pi r^2) from one map, searched with the density options d;
  // with edges, only the part of the disc that lies on the surface counts (edgeShare).
  Color estimate(const PhotonMap& map, const SurfaceHit& h, const Frame& frame, Vec3 wo, const DensityOptions& d,
                 bool edges = false) const {
    thread_local PhotonMap::Neighbours nb;
    thread_local std::vector<uint8_t> keep;
    // At edges, photons of this surface only: those of a face meeting it at an edge (the top face
    // above the front face of a block, a wall beside the floor) would otherwise be moved onto the
    // tangent plane and counted as this surface's light beyond its edge (+38 % in the pixel row
    // below a block's lit top edge, TheDirectMapAgreesWithThePathTracerBelowAConvexEdge).
    DensityOptions own = d;
    if (edges) own.minNormalCos = std::max(d.minNormalCos, kSameSurfaceCos);
    map.nearest(h.p, frame.n, own, nb);
    if (nb.index.empty() || !(nb.radius2 > 0)) return {};
    keep.clear();
    const double share = edges ? edgeShare(map, nb, h, frame, own, keep) : 1.0;
    Color sum;
    for (size_t j = 0; j < nb.index.size(); ++j) {
      if (!keep.empty() && !keep[j]) continue;
      const uint32_t i = nb.index[j];
      sum += h.material->eval(wo, frame.toLocal(-map.direction(i)), h.uv) * map.power(i) *
             PhotonMap::kernelWeight(d.kernel, nb.dist2[j], nb.radius2);
    }
    return sum / (kPi * nb.radius2 * share);
  }

  // The surface at the point q of the tangent plane at x (normal n, disc radius r): a probe from
  // 0.3 r above the plane to 0.3 r below it meets a surface within 60 degrees of the plane
  // (facets of a curved surface included), and no wall stands between x and q (a ray across,
  // 0.1 r above the plane: beyond a concave corner the plane runs into the wall, whose photons
  // are not this surface's).
  bool surfaceAt(Vec3 x, Vec3 n, Vec3 q, double r) const {
    SurfaceHit hit;
    double t = 0;
    const double eps = 0.3 * r;
    const Ray probe{q + n * eps, -n, 0, 2 * eps};
    if (!scene_.intersect(probe, hit, t) || std::abs(dot(hit.ng, n)) < 0.5) return false;
    const Ray across{x + n * (0.1 * r), q - x, 0, 1};
    return !scene_.intersect(across, hit, t);
  }

  // The share of the estimate's disc (weighted by the kernel) that lies on the surface, where it
  // ends within the disc (an open edge, a convex edge, the foot of a wall); keep[j]: photon j
  // lies on that part (empty: all do). The photons are put in their eighths of the disc on the
  // tangent plane (as the search measured them: moved along their direction, or straight onto
  // it). Where every eighth holds one the surface is taken to go on. Otherwise each eighth is
  // probed at 3/4 of the radius on its middle (surfaceAt); those without surface are off.
  //   - One run of at most four off eighths is a straight edge (at any distance h < r from x it
  //     leaves at most half the disc): its distance is found by bisection along the run's middle
  //     (six probes, to r / 85), and the share is the kernel's weight below that chord
  //     (chordShare), exact for a straight edge whatever the kernel. The photons beyond the chord
  //     are left out.
  //   - Anything else (a corner, a slot) keeps the eighths: the share is the on eighths' (exact
  //     for a radial kernel), and the photons in off eighths are left out.
  // Estimates from fewer than a quarter of k photons are left as they are (they are small, and
  // probing them costs most); at least one eighth stays on.
  double edgeShare(const PhotonMap& map, const PhotonMap::Neighbours& nb, const SurfaceHit& h, const Frame& frame,
                   const DensityOptions& d, std::vector<uint8_t>& keep) const {
    keep.clear();
    if (4 * nb.index.size() < static_cast<size_t>(d.k)) return 1;
    const Vec3 x = h.p, n = frame.n;
    const double minCos = std::max(1e-6, d.tangentMinCos);
    thread_local std::vector<Vec2> plane;  // the photons' offsets on the tangent plane (s, t)
    plane.resize(nb.index.size());
    uint32_t occupied = 0;
    for (size_t j = 0; j < nb.index.size(); ++j) {
      const uint32_t i = nb.index[j];
      const Vec3 p = map.position(i), dir = map.direction(i);
      Vec3 v = p - x;
      const double dn = dot(dir, n);
      if (d.tangentPlane && std::abs(dn) > minCos) v = v + dir * (dot(x - p, n) / dn);
      else v = v - n * dot(v, n);
      plane[j] = {dot(v, frame.s), dot(v, frame.t)};
      occupied |= 1u << octant(plane[j].x, plane[j].y);
    }
    if (occupied == 0xffu) return 1;
    const double r = std::sqrt(nb.radius2);
    auto at = [&](double angle, double t) { return x + (frame.s * std::cos(angle) + frame.t * std::sin(angle)) * (t * r); };
    uint32_t off = 0;
    for (int s = 0; s < 8; ++s)
      if (!surfaceAt(x, n, at((s + 0.5) * (kPi / 4), 0.75), r)) off |= 1u << s;
    if (off == 0 || off == 0xffu) return 1;
    // One cyclic run of off eighths: its first eighth and length.
    int first = -1, runs = 0, count = std::popcount(off);
    for (int s = 0; s < 8; ++s)
      if ((off >> s & 1u) && !(off >> ((s + 7) % 8) & 1u)) {
        first = s;
        ++runs;
      }
    keep.assign(nb.index.size(), 1);
    if (runs == 1 && count <= 4) {
      const double angle = (first + 0.5 * count) * (kPi / 4);
      double lo = 0, hi = 0.75;
      for (int step = 0; step < 6; ++step) {
        const double mid = 0.5 * (lo + hi);
        (surfaceAt(x, n, at(angle, mid), r) ? lo : hi) = mid;
      }
      const double edge = 0.5 * (lo + hi), ca = std::cos(angle), sa = std::sin(angle);
      for (size_t j = 0; j < plane.size(); ++j)
        if (plane[j].x * ca + plane[j].y * sa > edge * r) keep[j] = 0;
      return chordShare(d.kernel, edge);
    }
    for (size_t j = 0; j < plane.size(); ++j)
      if (off >> octant(plane[j].x, plane[j].y) & 1u) keep[j] = 0;
    return 1 - count / 8.0;
  }

  // The kernel's weight over the part of the unit disc below the chord y = c (0 <= c <= 1),
  // over its weight on the whole disc: (pi - integral_c^1 g(y) dy) / pi, g the kernel integrated
  // across the disc at height y (box: 2 w, epanechnikov: 8/3 w^3, cone:
  // 3 w - 3/2 y^2 ln((1 + w) / (1 - w)), w = sqrt(1 - y^2)), from a table of 257 heights.
  static double chordShare(DensityKernel kernel, double c) {
    constexpr int kSteps = 256;
    static const auto tables = [] {
      std::array<std::array<double, kSteps + 1>, 3> t{};
      for (int k = 0; k < 3; ++k) {
        auto g = [k](double y) {
          const double w = std::sqrt(std::max(0.0, 1 - y * y));
          if (k == 0) return 2 * w;
          if (k == 1) return 8.0 / 3.0 * w * w * w;
          return w >= 1 ? 3.0 : 3 * w - 1.5 * y * y * std::log((1 + w) / std::max(1e-300, 1 - w));
        };
        // Above each height, by Simpson's rule on 64 panels per table step, from the top down.
        t[static_cast<size_t>(k)][kSteps] = 0;
        for (int i = kSteps - 1; i >= 0; --i) {
          const double a = static_cast<double>(i) / kSteps, b = static_cast<double>(i + 1) / kSteps;
          double sum = 0;
          constexpr int kPanels = 64;
          for (int p = 0; p < kPanels; ++p) {
            const double y0 = a + (b - a) * p / kPanels, y1 = a + (b - a) * (p + 1) / kPanels;
            sum += (y1 - y0) / 6 * (g(y0) + 4 * g(0.5 * (y0 + y1)) + g(y1));
          }
          t[static_cast<size_t>(k)][static_cast<size_t>(i)] = t[static_cast<size_t>(k)][static_cast<size_t>(i) + 1] + sum;
        }
      }
      return t;
    }();
    const auto& t = tables[kernel == DensityKernel::Box ? 0 : kernel == DensityKernel::Epanechnikov ? 1 : 2];
    const double f = std::clamp(c, 0.0, 1.0) * kSteps;
    const int i = std::min(kSteps - 1, static_cast<int>(f));
    const double above = t[static_cast<size_t>(i)] + (f - i) * (t[static_cast<size_t>(i) + 1] - t[static_cast<size_t>(i)]);
    return 1 - above / kPi;
  }

  // The sector of angle atan2(b, a) in eighths of a turn, 0-7.
  static int octant(double a, double b) {
    if (b >= 0) return a > 0 ? (b < a ? 0 : 1) : (b > -a ? 2 : 3);
    return a < 0 ? (-b < -a ? 4 : 5) : (-b > a ? 6 : 7);
  }

  Color directLight(const SurfaceHit& h, const Frame& frame, Vec3 wo, Rng& rng) const {
    if (o_.direct == DirectMode::Map) return estimate(maps_.direct, h, frame, wo, sharp_, o_.edgeCorrection);
    const size_t nLights = scene_.lights.size();
    if (nLights == 0) return {};
    // Light selection: by power (sample), or by the nearby direct photons' lights (guided,
    // mixed with 20 % of the power-based choice so every light keeps a chance).
    thread_local std::vector<double> weights, fromPhotons;
    weights.resize(nLights);
    for (size_t i = 0; i < nLights; ++i) weights[i] = scene_.lightSelectionPdf(static_cast<int>(i));
    if (o_.direct == DirectMode::Guided) {
      thread_local PhotonMap::Neighbours nb;
      maps_.direct.nearest(h.p, frame.n, o_.density, nb);
      fromPhotons.assign(nLights, 0.0);
      double total = 0;
      for (uint32_t i : nb.index) {
        const double l = maps_.direct.power(i).luminance();
        fromPhotons[static_cast<size_t>(maps_.direct.light(i))] += l;
        total += l;
      }
      if (total > 0)
        for (size_t i = 0; i < nLights; ++i) weights[i] = 0.2 * weights[i] + 0.8 * fromPhotons[i] / total;
    }
    Color L;
    for (int s = 0; s < o_.lightSamples; ++s) {
      double u = rng.uniform(), acc = 0;
      size_t li = 0;
      for (; li + 1 < nLights; ++li) {
        acc += weights[li];
        if (u < acc) break;
      }
      const double sel = weights[li];
      if (!(sel > 0)) continue;
      const auto ls = scene_.lights[li]->sampleLi(h.p, {rng.uniform(), rng.uniform(), rng.uniform()});
      if (!ls || !(ls->pdf > 0) || ls->Li.isBlack()) continue;
      const Vec3 wi = frame.toLocal(ls->wi);
      const Color f = h.material->eval(wo, wi, h.uv);
      if (f.isBlack()) continue;
      const Vec3 from = spawnPoint(h.p, h.ng, ls->wi);
      if (!scene_.visible(from, h.p + ls->wi * (ls->dist * (1 - 1e-6)))) continue;
      L += f * ls->Li * (std::abs(wi.z) / (sel * ls->pdf));
    }
    return L / o_.lightSamples;
  }

  // Radiance leaving y towards the gather ray's origin: the surface's diffuse reflectance over pi
  // times the precomputed irradiance there.
  Color gatherLookup(const SurfaceHit& y, const Frame& frame) const {
    return y.material->albedo(y.uv) * irradiance_.lookup(y.p, frame.n) / kPi;
  }

  Color indirect(const SurfaceHit& h, const Frame& frame, Vec3 wo, Rng& rng) const {
    if (!o_.finalGather) return estimate(maps_.global, h, frame, wo, o_.density);
    Color sum;
    for (int g = 0; g < o_.gatherRays; ++g) {
      const auto bs = h.material->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
      if (!bs || !(bs->pdf > 0)) continue;
      Color beta = bs->f * (std::abs(bs->wi.z) / bs->pdf);
      Vec3 dir = frame.toWorld(bs->wi);
      Ray ray = spawnRay(h.p, h.ng, dir);
      for (int bounce = 0; bounce < 8; ++bounce) {
        SurfaceHit y;
        double t = 0;
        if (!scene_.intersect(ray, y, t) || y.light >= 0 || !y.material) break;
        const Frame fy = Frame::fromNormal(shadingNormal(y, ray.d));
        const Vec3 woY = fy.toLocal(-ray.d);
        if (!y.material->delta()) {
          if (!y.material->albedo(y.uv).isBlack()) {  // diffuse: the precomputed irradiance, reflected
            sum += beta * gatherLookup(y, fy);
            break;
          }
          // Glossy: what it sends towards h depends on where its light comes from, which the
          // irradiance (and the albedo, 0) cannot say. Its direct light and caustics as at a camera
          // hit, then the gather path goes on by its BSDF to the surface its reflection sees.
          sum += beta * (directLight(y, fy, woY, rng) + estimate(maps_.caustic, y, fy, woY, sharp_, o_.edgeCorrection));
        }
        const auto b2 = y.material->sample(woY, y.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
        if (!b2 || !(b2->pdf > 0)) break;
        beta *= b2->f * (std::abs(b2->wi.z) / b2->pdf);
        dir = fy.toWorld(b2->wi);
        ray = spawnRay(y.p, y.ng, dir);
      }
    }
    return sum / o_.gatherRays;
  }

  Color Li(Ray ray, Rng& rng) const {
    Color L, beta(1);
    for (int depth = 0; depth < o_.maxDepth; ++depth) {
      SurfaceHit h;
      double tSurf = 0;
      const bool hitSurf = scene_.intersect(ray, h, tSurf);
      // Impostors seen directly or through specular surfaces; the ray goes on through them.
      scene_.forEachImpostor(ray, hitSurf ? tSurf : ray.tmax, [&](int, Color Le) { L += beta * Le; });
      if (!hitSurf) break;
      if (h.light >= 0) return L + beta * scene_.lights[static_cast<size_t>(h.light)]->surfaceLe(h.ng, ray.d);
      if (!h.material) break;
      const Frame frame = Frame::fromNormal(shadingNormal(h, ray.d));
      const Vec3 wo = frame.toLocal(-ray.d);
      if (!h.material->delta()) {
        L += beta * (directLight(h, frame, wo, rng) + estimate(maps_.caustic, h, frame, wo, sharp_, o_.edgeCorrection) + indirect(h, frame, wo, rng));
        break;
      }
      const auto bs = h.material->sample(wo, h.uv, rng.uniform(), {rng.uniform(), rng.uniform()});
      if (!bs || !(bs->pdf > 0)) break;
      beta *= bs->f * (std::abs(bs->wi.z) / bs->pdf);
      const Vec3 dir = frame.toWorld(bs->wi);
      ray = spawnRay(h.p, h.ng, dir);
    }
    return L;
  }

 private:
  const Scene& scene_;
  const PhotonMaps& maps_;
  const PhotonRenderOptions& o_;
  DensityOptions sharp_;  // the direct and caustic maps' estimates: o_.density within o_.directRadius
  IrradiancePoints irradiance_;
};

}  // namespace

Image renderPhotonMap(const Scene& scene, const PhotonRenderOptions& o, PhotonRenderStats* stats) {
  if (o.spp < 1 || o.gatherRays < 1 || o.lightSamples < 1) failParameter("spp", "camera samples, gather rays and light samples must each be at least 1");
  if (o.density.k < 1 || !(o.density.maxRadius > 0)) fail("photonmap: k must be at least 1 and the radius positive");
  const PhotonMaps maps = tracePhotons(scene, o.photons, o.seed, o.maxDepth, o.photonNumbers);
  PhotonRenderer renderer(scene, maps, o);
  const auto t1 = std::chrono::steady_clock::now();
  if (o.finalGather) renderer.precompute();
  const auto t2 = std::chrono::steady_clock::now();
  const Camera& cam = scene.camera;
  const int W = cam.resX, H = cam.resY;
  Image img(W, H, 3);
  Progress progress("render (photon map)", H);
  const uint64_t seed = o.seed ^ 0x72656e646572ULL;
  std::atomic<int64_t> nonFinite{0};
  parallelFor(0, H, [&](int64_t y) {
    for (int x = 0; x < W; ++x) {
      Rng rng(seed, static_cast<uint64_t>(y) * static_cast<uint64_t>(W) + static_cast<uint64_t>(x));
      Color c;
      for (int s = 0; s < o.spp; ++s) {
        const Ray r = cam.generate(x + rng.uniform(), static_cast<double>(y) + rng.uniform(), {rng.uniform(), rng.uniform()});
        const Color l = renderer.Li(r, rng);
        if (std::isfinite(l.r) && std::isfinite(l.g) && std::isfinite(l.b)) c += l;
        else nonFinite.fetch_add(1, std::memory_order_relaxed);
      }
      c = c / o.spp;
      float* p = img.pixel(x, static_cast<int>(y));
      p[0] = static_cast<float>(c.r);
      p[1] = static_cast<float>(c.g);
      p[2] = static_cast<float>(c.b);
    }
    progress.advance();
  });
  progress.done();
  const auto t3 = std::chrono::steady_clock::now();
  if (stats) {
    stats->tableSeconds = scene.tableSeconds;
    stats->emitSeconds = maps.emitSeconds;
    stats->precomputeSeconds = std::chrono::duration<double>(t2 - t1).count();
    stats->renderSeconds = std::chrono::duration<double>(t3 - t2).count();
    stats->emitted = maps.emitted;
    stats->stored = maps.stored();
    stats->nonFinite = nonFinite.load();
  }
  return img;
}

}  // namespace luxfield
